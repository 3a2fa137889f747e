"""A unittest base class for the Python client tests that talk to a live
engramd: one server (and fresh knowledge base) for each test class, a
client per role, and an assertion on the EngramError a call raises.

It is not a test module (the CMake entry runs only test_*.py); the test
modules that share this set-up import it.
"""

from __future__ import annotations

import unittest

from engramd_testing import ADMIN, READER, ROBOT, TEACHER, Engramd

from engram_client import Client, EngramError


class LiveServerTest(unittest.TestCase):
    """One engramd for the class; ``admin``, ``teacher``, ``robot`` and
    ``reader`` are clients with that role's token. The server is shared by
    the class's tests, so each test teaches under its own names. Subclasses
    that need more set-up extend setUpClass/tearDownClass and call these."""

    @classmethod
    def setUpClass(cls):
        cls.server = Engramd().start()
        cls.url = cls.server.url
        # The suite also runs against the sanitizer build on a shared
        # 2-core machine, where one grasp plan has taken more than the
        # client's default 30 s: a generous deadline, so a slow answer is
        # not taken for a lost one.
        cls.admin = Client(cls.url, ADMIN, timeout=600)
        cls.teacher = Client(cls.url, TEACHER, timeout=600)
        cls.robot = Client(cls.url, ROBOT, timeout=600)
        cls.reader = Client(cls.url, READER, timeout=600)

    @classmethod
    def tearDownClass(cls):
        for c in (cls.admin, cls.teacher, cls.robot, cls.reader):
            c.close()
        cls.server.__exit__()

    def assertEngramError(self, code, http_status, call, *args, **kwargs):
        """Runs ``call(*args, **kwargs)``, asserts that it raises an
        EngramError with this code and HTTP status, and returns it."""
        with self.assertRaises(EngramError) as ctx:
            call(*args, **kwargs)
        self.assertEqual(ctx.exception.code, code, ctx.exception)
        self.assertEqual(ctx.exception.http_status, http_status)
        return ctx.exception
