"""engram_client: talk to an engram knowledge server (engramd) from Python.

    from engram_client import Client
    engram = Client("http://127.0.0.1:8080", token="...")
    engram.teach("mug", "mug_view.pcd")
    print(engram.recognize("another_view.pcd")["category"])

Standard library only (Python 3.9 or newer); NumPy arrays are accepted as
clouds when NumPy is installed. See clients/python/README.md and
docs/clients.md.
"""

from engram_client.client import DEFAULT_URL, Client
from engram_client.cloud import Cloud, CloudLike, as_cloud, decode_points
from engram_client.errors import EngramError, code_for_http_status
from engram_client.pose import Pose, as_pose

__version__ = "0.1.0"

__all__ = [
    "Client",
    "Cloud",
    "CloudLike",
    "DEFAULT_URL",
    "EngramError",
    "Pose",
    "as_cloud",
    "as_pose",
    "code_for_http_status",
    "decode_points",
    "__version__",
]
