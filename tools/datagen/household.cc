#include "tools/datagen/household.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "tools/datagen/object_parts.h"

namespace engram::datagen {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kSegments = 32;

using Profile = std::vector<Eigen::Vector2d>;
using Builder = std::function<ObjectModel(Rng&)>;

const Eigen::Matrix3d kIdentity = Eigen::Matrix3d::Identity();
// Lying on its side, its axis along y.
Eigen::Matrix3d Toppled() { return AxisAngle(Eigen::Vector3d::UnitX(), 90); }
Eigen::Matrix3d UpsideDown() {
  return AxisAngle(Eigen::Vector3d::UnitX(), 180);
}
// Rolled about y so that +x (the handle side) points up.
Eigen::Matrix3d HandleUp() { return AxisAngle(Eigen::Vector3d::UnitY(), -90); }

struct Drawer {
  Rng& rng;
  ObjectModel& model;
  double operator()(const std::string& name, double lo, double hi) {
    const double v = rng.Uniform(lo, hi);
    model.parameters.emplace_back(name, v);
    return v;
  }
};

// The closed profile of a container: the outer wall from the centre of the
// base to the rim, then the inner wall back down, `wall` thick.
Profile Container(const Profile& outer, double wall) {
  Profile p;
  p.emplace_back(0.0, outer.front().y());
  for (const auto& q : outer) {
    if (q.x() > 0) p.push_back(q);
  }
  for (auto it = outer.rbegin(); it != outer.rend(); ++it) {
    const double r = it->x() - wall;
    if (r <= 0) break;
    p.emplace_back(r, std::max(it->y(), outer.front().y() + wall));
  }
  p.emplace_back(0.0, outer.front().y() + wall);
  return p;
}

// Outer wall of a rounded container: from a foot of radius `foot` up to the
// rim radius `rim` at height `height`, along a quarter ellipse.
Profile RoundedWall(double foot, double rim, double height, int steps = 10) {
  Profile p;
  for (int i = 0; i <= steps; ++i) {
    const double s = 0.5 * kPi * i / steps;
    p.emplace_back(foot + (rim - foot) * std::sin(s),
                   height * (1.0 - std::cos(s)));
  }
  return p;
}

// A loop handle on +x: a half ellipse from (r, z0) out to r + reach and back
// to (r, z1), swept with a tube of radius `thickness`.
TriangleMesh LoopHandle(double r, double z0, double z1, double reach,
                        double thickness) {
  std::vector<Eigen::Vector3d> path;
  std::vector<double> radii;
  const double zc = 0.5 * (z0 + z1), hz = 0.5 * (z1 - z0);
  for (int i = 0; i <= 12; ++i) {
    const double a = -0.5 * kPi + kPi * i / 12;
    // Start and end slightly inside the wall so the handle joins it.
    path.emplace_back(r - thickness + (reach + thickness) * std::cos(a), 0.0,
                      zc + hz * std::sin(a));
    radii.push_back(thickness);
  }
  return TubeMesh(path, radii, 10, true);
}

// The lathe of Container(outer, wall) as part "body", its inner wall and
// floor as part "inside". Lathe emits the triangles of consecutive profile
// points in order, so the outer wall and the rim are the triangles of the
// profile up to the first inner point.
void AddContainer(ObjectModel& m, const Profile& outer, double wall) {
  const Profile p = Container(outer, wall);
  const size_t first = m.mesh.triangles.size();
  AddPart(m, "body", Lathe(p, kSegments));
  const auto outer_points = static_cast<size_t>(
      std::count_if(outer.begin(), outer.end(),
                    [](const Eigen::Vector2d& q) { return q.x() > 0; }));
  const Profile rim(p.begin(), p.begin() + static_cast<std::ptrdiff_t>(std::min(
                                               p.size(), outer_points + 2)));
  MarkTriangles(m, "inside", first + Lathe(rim, kSegments).triangles.size(),
                m.mesh.triangles.size());
}

Eigen::AlignedBox3d Box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return Eigen::AlignedBox3d(lo, hi);
}

ObjectModel Can(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double r = draw("radius", 0.026, 0.05);
  const double h = r * draw("height_over_radius", 2.2, 3.8);
  const double c = 0.006;
  AddPart(m, "ends",
          Lathe({{0, 0}, {r - c, 0}, {r, c}, {r, h - c}, {r - c, h}, {0, h}},
                kSegments));
  // The label wraps the straight side wall.
  MarkPart(m, "label", [](const Eigen::Vector3d&, const Eigen::Vector3d& n) {
    return std::abs(n.z()) < 0.3;
  });
  m.poses = {{"upright", kIdentity, kSideWrap},
             {"toppled", Toppled(), kTopAcross}};
  m.grasp_region_O = Bounds(m.mesh);
  return m;
}

ObjectModel Bottle(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double r = draw("radius", 0.025, 0.045);
  const double body = r * draw("body_over_radius", 3.0, 5.0);
  const double neck_r = r * draw("neck_over_radius", 0.3, 0.45);
  const double shoulder = r * draw("shoulder_over_radius", 0.8, 1.5);
  const double neck = draw("neck_length", 0.02, 0.05);
  Profile p = {{0, 0}, {r, 0}, {r, body}};
  for (int i = 1; i <= 6; ++i) {
    const double s = 0.5 * kPi * i / 6;
    p.emplace_back(neck_r + (r - neck_r) * std::cos(s),
                   body + shoulder * std::sin(s));
  }
  const double top = body + shoulder + neck;
  p.emplace_back(neck_r, top);
  p.emplace_back(0, top);
  AddPart(m, "body", Lathe(p, kSegments));
  MarkPart(m, "label",
           [body](const Eigen::Vector3d& at, const Eigen::Vector3d& n) {
             return std::abs(n.z()) < 0.3 && at.z() < body;
           });
  // The cap covers the neck.
  MarkPart(m, "cap",
           [cap = body + shoulder](const Eigen::Vector3d& at,
                                   const Eigen::Vector3d&) {
             return at.z() > cap + 1e-9;
           });
  m.poses = {{"upright", kIdentity, kSideWrap},
             {"toppled", Toppled(), kTopAcross}};
  m.grasp_region_O = Box({-r, -r, 0}, {r, r, body});
  return m;
}

ObjectModel Glass(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double r = draw("rim_radius", 0.03, 0.045);
  const double rb = r * draw("base_over_rim", 0.7, 0.9);
  const double h = r * draw("height_over_radius", 2.2, 3.5);
  AddPart(m, "body", Lathe(Container({{rb, 0}, {r, h}}, 0.003), kSegments));
  m.poses = {{"upright", kIdentity, kSideWrap},
             {"upside_down", UpsideDown(), kSideWrap},
             {"toppled", Toppled(), kTopAcross}};
  m.grasp_region_O = Bounds(m.mesh);
  return m;
}

ObjectModel HandledCup(Rng& rng, double h_lo, double h_hi, double taper_lo,
                       double taper_hi, double reach_lo, double reach_hi) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double r = draw("radius", 0.035, 0.05);
  const double h = r * draw("height_over_radius", h_lo, h_hi);
  const double rb = r * draw("base_over_rim", taper_lo, taper_hi);
  const double wall = 0.004;
  AddContainer(m, RoundedWall(rb, r, h, 4), wall);
  // The wall at the handle's height is between rb and r; attach at r.
  const double reach = r * draw("handle_reach_over_radius", reach_lo, reach_hi);
  const double t = draw("handle_thickness", 0.005, 0.008);
  const double z0 = h * 0.22, z1 = h * 0.82;
  AddPart(m, "handle", LoopHandle(r - 0.002, z0, z1, reach, t));
  m.poses = {{"upright", kIdentity, kHandle},
             {"upside_down", UpsideDown(), kHandle},
             {"toppled", HandleUp(), kTopAcross}};
  m.grasp_region_O = Box({r - t, -t, z0 - t}, {r + reach + t, t, z1 + t});
  return m;
}

ObjectModel Mug(Rng& rng) {
  return HandledCup(rng, 1.9, 2.7, 0.92, 1.0, 0.55, 0.85);
}
ObjectModel Cup(Rng& rng) {
  return HandledCup(rng, 1.0, 1.45, 0.6, 0.75, 0.45, 0.7);
}

ObjectModel RoundContainer(Rng& rng, double r_lo, double r_hi, double h_lo,
                           double h_hi, double foot_lo, double foot_hi,
                           double wall) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double r = draw("rim_radius", r_lo, r_hi);
  const double h = r * draw("height_over_radius", h_lo, h_hi);
  const double foot = r * draw("foot_over_radius", foot_lo, foot_hi);
  AddContainer(m, RoundedWall(foot, r, h), wall);
  m.poses = {{"upright", kIdentity, kRimPinch},
             {"upside_down", UpsideDown(), kRimPinch}};
  m.grasp_region_O = Box({-r, -r, 0.7 * h}, {r, r, h});
  return m;
}

ObjectModel Bowl(Rng& rng) {
  return RoundContainer(rng, 0.06, 0.1, 0.45, 0.7, 0.4, 0.55, 0.004);
}
ObjectModel Plate(Rng& rng) {
  return RoundContainer(rng, 0.09, 0.14, 0.08, 0.16, 0.55, 0.7, 0.003);
}

ObjectModel Jar(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double r = draw("radius", 0.035, 0.06);
  const double body = r * draw("body_over_radius", 1.4, 2.4);
  const double neck_r = r * draw("neck_over_radius", 0.78, 0.9);
  const double lid_h = draw("lid_height", 0.012, 0.022);
  const double lid_r = neck_r + 0.003;
  const double c = 0.008;
  AddPart(m, "body",
          Lathe({{0, 0},
                 {r - c, 0},
                 {r, c},
                 {r, body},
                 {neck_r, body + 0.6 * (r - neck_r) + 0.004},
                 {lid_r, body + 0.6 * (r - neck_r) + 0.004},
                 {lid_r, body + 0.6 * (r - neck_r) + 0.004 + lid_h},
                 {0, body + 0.6 * (r - neck_r) + 0.004 + lid_h}},
                kSegments));
  MarkPart(m, "label",
           [body](const Eigen::Vector3d& at, const Eigen::Vector3d& n) {
             return std::abs(n.z()) < 0.3 && at.z() < body;
           });
  MarkPart(m, "lid",
           [lid = body + 0.6 * (r - neck_r) + 0.004](const Eigen::Vector3d& at,
                                                     const Eigen::Vector3d&) {
             return at.z() > lid - 1e-9;
           });
  m.poses = {{"upright", kIdentity, kSideWrap},
             {"toppled", Toppled(), kTopAcross}};
  m.grasp_region_O = Box({-r, -r, 0}, {r, r, body});
  return m;
}

ObjectModel WineGlass(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double r = draw("bowl_radius", 0.032, 0.045);
  const double bowl_h = r * draw("bowl_height_over_radius", 1.4, 2.0);
  const double stem = draw("stem_length", 0.06, 0.1);
  const double base = draw("base_radius", 0.028, 0.038);
  Profile outer = {{base, 0}, {base, 0.003}, {0.005, 0.008}, {0.004, stem}};
  for (int i = 1; i <= 8; ++i) {
    const double s = 0.5 * kPi * i / 8;
    outer.emplace_back(
        0.004 + (r - 0.004) * std::sin(s),
        stem + bowl_h * (1 - std::cos(s)) * 0.55 + bowl_h * 0.45 * i / 8);
  }
  Profile p = {{0, 0}};
  p.insert(p.end(), outer.begin(), outer.end());
  // Inner wall of the bowl back down to the stem.
  for (int i = 8; i >= 1; --i) {
    const Eigen::Vector2d q = outer[static_cast<size_t>(3 + i)];
    if (q.x() - 0.002 <= 0.003) break;
    p.emplace_back(q.x() - 0.002, q.y());
  }
  p.emplace_back(0, stem + 0.004);
  AddPart(m, "body", Lathe(p, kSegments));
  m.poses = {{"upright", kIdentity, kSideWrap},
             {"toppled", Toppled(), kTopAcross}};
  m.grasp_region_O = Box({-0.006, -0.006, 0.01}, {0.006, 0.006, stem});
  return m;
}

ObjectModel Teapot(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double r = draw("body_radius", 0.06, 0.08);
  const double h = r * draw("height_over_radius", 1.0, 1.3);
  Profile p = {{0, 0}};
  for (int i = 0; i <= 10; ++i) {
    const double s = kPi * i / 10;
    const double base = i <= 5 ? 0.55 : 0.35;
    p.emplace_back(r * (base + (1 - base) * std::sin(s)),
                   0.5 * h * (1 - std::cos(s)));
  }
  p.emplace_back(0, h);
  AddPart(m, "body", Lathe(p, kSegments));
  AddPart(m, "lid",
          Transformed(EllipsoidMesh({0.012, 0.012, 0.01}, 6, 10),
                      Eigen::Isometry3d(Eigen::Translation3d(0, 0, h))));
  const double reach = r * draw("handle_reach_over_radius", 0.45, 0.7);
  AddPart(m, "handle", LoopHandle(r * 0.9, 0.3 * h, 0.85 * h, reach, 0.007));
  const double spout = r * draw("spout_over_radius", 0.7, 1.1);
  AddPart(m, "spout",
          TubeMesh({{-0.8 * r, 0, 0.35 * h},
                    {-r - 0.4 * spout, 0, 0.55 * h},
                    {-r - spout, 0, 0.8 * h}},
                   {0.016, 0.011, 0.007}, 10, true));
  m.poses = {{"upright", kIdentity, kHandle},
             {"toppled", HandleUp(), kTopAcross}};
  m.grasp_region_O =
      Box({0.9 * r, -0.01, 0.3 * h}, {0.9 * r + reach + 0.01, 0.01, 0.85 * h});
  return m;
}

ObjectModel FryingPan(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double r = draw("radius", 0.1, 0.14);
  const double h = draw("depth", 0.035, 0.05);
  AddContainer(m, {{0.8 * r, 0}, {0.95 * r, 0.7 * h}, {r, h}}, 0.004);
  const double len = r * draw("handle_over_radius", 1.0, 1.4);
  const double hr = draw("handle_radius", 0.008, 0.012);
  AddPart(m, "handle",
          TubeMesh({{0.9 * r, 0, 0.7 * h},
                    {r + 0.3 * len, 0, 0.9 * h},
                    {r + len, 0, 1.2 * h}},
                   {hr, hr, hr * 1.2}, 10, true));
  m.poses = {{"upright", kIdentity, kHandle},
             {"upside_down", UpsideDown(), kHandle}};
  m.grasp_region_O = Box({r, -hr, 0.7 * h - hr}, {r + len, hr, 1.2 * h + hr});
  return m;
}

ObjectModel CookingPot(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double r = draw("radius", 0.08, 0.12);
  const double h = r * draw("height_over_radius", 0.8, 1.2);
  AddContainer(m, {{r, 0}, {r, h}}, 0.004);
  const double reach = draw("handle_reach", 0.025, 0.04);
  TriangleMesh handle = LoopHandle(r, 0.78 * h, 0.95 * h, reach, 0.006);
  AddPart(m, "handle", handle);
  AddPart(m, "handle",
          Transformed(handle, Eigen::Isometry3d(Eigen::AngleAxisd(
                                  kPi, Eigen::Vector3d::UnitZ()))));
  m.poses = {{"upright", kIdentity, kHandle},
             {"upside_down", UpsideDown(), kHandle}};
  m.grasp_region_O =
      Box({r, -0.006, 0.78 * h - 0.006}, {r + reach + 0.006, 0.006, h});
  return m;
}

ObjectModel CerealBox(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double w = draw("width", 0.15, 0.22);
  const double d = draw("depth", 0.05, 0.08);
  const double h = draw("height", 0.2, 0.32);
  AddPart(m, "sides", BoxMesh({w, d, h}));
  // The printed front and back are the large faces (normal along y).
  MarkPart(m, "front", [](const Eigen::Vector3d&, const Eigen::Vector3d& n) {
    return std::abs(n.y()) > 0.9;
  });
  m.poses = {{"upright", kIdentity, kBoxTop},
             {"lying_flat", Toppled(), kFlatEdge},
             {"on_side", AxisAngle(Eigen::Vector3d::UnitY(), 90), kBoxTop}};
  m.grasp_region_O = Bounds(m.mesh);
  return m;
}

ObjectModel Book(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double w = draw("width", 0.13, 0.2);
  const double l = draw("length", 0.18, 0.28);
  const double t = draw("thickness", 0.015, 0.05);
  AddPart(m, "pages", BoxMesh({w, l, t}));
  // The covers (normal along z) and the spine (the -x side).
  MarkPart(m, "cover", [](const Eigen::Vector3d&, const Eigen::Vector3d& n) {
    return std::abs(n.z()) > 0.9 || n.x() < -0.9;
  });
  m.poses = {{"lying_flat", kIdentity, kFlatEdge},
             {"standing", AxisAngle(Eigen::Vector3d::UnitY(), 90), kBoxTop}};
  m.grasp_region_O = Bounds(m.mesh);
  return m;
}

ObjectModel CellPhone(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double w = draw("width", 0.06, 0.08);
  const double l = draw("length", 0.12, 0.16);
  const double t = draw("thickness", 0.007, 0.011);
  AddPart(m, "case", BoxMesh({w, l, t}));
  MarkPart(m, "screen",
           [t](const Eigen::Vector3d& at, const Eigen::Vector3d& n) {
             return n.z() > 0.9 && at.z() > t - 1e-9;
           });
  // A camera bump on the back makes face-up and face-down differ.
  AddPart(m, "camera",
          Transformed(BoxMesh({0.02, 0.03, 0.0015}),
                      Eigen::Isometry3d(
                          Eigen::Translation3d(w * 0.25, l * 0.32, -0.0015))));
  m.poses = {{"face_up", kIdentity, kFlatEdge},
             {"face_down", UpsideDown(), kFlatEdge}};
  m.grasp_region_O = Bounds(m.mesh);
  return m;
}

ObjectModel RemoteControl(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double w = draw("width", 0.04, 0.055);
  const double l = draw("length", 0.15, 0.22);
  const double t = draw("thickness", 0.018, 0.03);
  AddPart(m, "body", BoxMesh({w, l, t}));
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 2; ++j) {
      AddPart(m, "buttons",
              Transformed(BoxMesh({0.012, 0.01, 0.004}),
                          Eigen::Isometry3d(Eigen::Translation3d(
                              (j - 0.5) * 0.45 * w, l * (0.3 - 0.12 * i), t))));
    }
  }
  m.poses = {{"face_up", kIdentity, kTopAcross},
             {"face_down", UpsideDown(), kTopAcross}};
  m.grasp_region_O = Bounds(m.mesh);
  return m;
}

ObjectModel Marker(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double r = draw("radius", 0.006, 0.011);
  const double l = draw("length", 0.11, 0.15);
  const double cap = l * draw("cap_fraction", 0.25, 0.4);
  AddPart(m, "barrel",
          Lathe({{0, 0},
                 {r + 0.0015, 0},
                 {r + 0.0015, cap},
                 {r, cap + 0.002},
                 {r, l - 0.012},
                 {0.4 * r, l},
                 {0, l}},
                16));
  MarkPart(m, "cap", [cap](const Eigen::Vector3d& at, const Eigen::Vector3d&) {
    return at.z() < cap + 0.002 - 1e-9;
  });
  MarkPart(m, "tip", [l](const Eigen::Vector3d& at, const Eigen::Vector3d&) {
    return at.z() > l - 0.012 + 1e-9;
  });
  m.poses = {{"standing", kIdentity, kSideWrap},
             {"lying", Toppled(), kTopAcross}};
  m.grasp_region_O = Bounds(m.mesh);
  return m;
}

// A flat handle from x = -len to 0, tapering; t thick, lying on z = 0.
TriangleMesh FlatHandle(double len, double w0, double w1, double t) {
  TriangleMesh h = ExtrudedPolygon(
      {{-len, -w1 / 2}, {0, -w0 / 2}, {0, w0 / 2}, {-len, w1 / 2}}, t);
  return Transformed(h, Eigen::Isometry3d(Eigen::Translation3d(0, 0, t / 2)));
}

ObjectModel Spoon(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double a = draw("bowl_length", 0.04, 0.06) / 2;
  const double b = a * draw("bowl_width_over_length", 0.55, 0.7);
  const double len = draw("handle_length", 0.1, 0.14);
  AddPart(m, "handle", FlatHandle(len, 0.008, 0.018, 0.003));
  // The bowl: the lower half of a flattened ellipsoid, resting on the table.
  AddPart(m, "head",
          Transformed(
              EllipsoidMesh({a, b, 0.009}, 8, 16),
              Eigen::Isometry3d(Eigen::Translation3d(a - 0.004, 0, 0.009))));
  m.poses = {{"face_up", kIdentity, kTopAcross},
             {"face_down", UpsideDown(), kTopAcross}};
  m.grasp_region_O = Box({-len, -0.01, 0}, {0, 0.01, 0.003});
  return m;
}

ObjectModel Fork(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double len = draw("handle_length", 0.1, 0.13);
  const double tine = draw("tine_length", 0.035, 0.05);
  const double w = draw("head_width", 0.02, 0.028);
  AddPart(m, "handle", FlatHandle(len, 0.008, 0.02, 0.003));
  AddPart(m, "head",
          Transformed(ExtrudedPolygon({{0, -0.004},
                                       {0.015, -w / 2},
                                       {0.02, -w / 2},
                                       {0.02, w / 2},
                                       {0.015, w / 2},
                                       {0, 0.004}},
                                      0.003),
                      Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.0015))));
  for (int i = 0; i < 4; ++i) {
    const double y = -w / 2 + 0.0015 + (w - 0.003) * i / 3.0;
    AddPart(m, "head",
            Transformed(BoxMesh({tine, 0.0025, 0.003}),
                        Eigen::Isometry3d(
                            Eigen::Translation3d(0.02 + tine / 2, y, 0))));
  }
  m.poses = {{"face_up", kIdentity, kTopAcross},
             {"face_down", UpsideDown(), kTopAcross}};
  m.grasp_region_O = Box({-len, -0.01, 0}, {0, 0.01, 0.003});
  return m;
}

ObjectModel Knife(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double blade = draw("blade_length", 0.09, 0.13);
  const double bw = draw("blade_width", 0.015, 0.025);
  const double hl = draw("handle_length", 0.08, 0.11);
  const double ht = draw("handle_thickness", 0.01, 0.015);
  AddPart(m, "handle",
          Transformed(BoxMesh({hl, 0.018, ht}),
                      Eigen::Isometry3d(Eigen::Translation3d(-hl / 2, 0, 0))));
  AddPart(m, "blade",
          Transformed(ExtrudedPolygon({{0, -bw / 2},
                                       {blade * 0.7, -bw / 2},
                                       {blade, bw / 2},
                                       {0, bw / 2}},
                                      0.002),
                      Eigen::Isometry3d(Eigen::Translation3d(0, 0, ht / 2))));
  m.poses = {{"lying", kIdentity, kTopAcross},
             {"flipped", UpsideDown(), kTopAcross}};
  m.grasp_region_O = Box({-hl, -0.009, 0}, {0, 0.009, ht});
  return m;
}

ObjectModel Hammer(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double len = draw("handle_length", 0.22, 0.32);
  const double hr = draw("handle_radius", 0.011, 0.016);
  const double head = draw("head_length", 0.08, 0.12);
  const double hs = draw("head_side", 0.022, 0.03);
  AddPart(
      m, "handle",
      TubeMesh({{-len, 0, hs / 2}, {0, 0, hs / 2}}, {hr, hr * 1.1}, 12, true));
  AddPart(m, "head",
          Transformed(BoxMesh({hs, head, hs}),
                      Eigen::Isometry3d(Eigen::Translation3d(hs / 2, 0, 0))));
  m.poses = {{"lying", kIdentity, kHandle}, {"on_side", Toppled(), kHandle}};
  m.grasp_region_O = Box({-len, -hr, hs / 2 - hr}, {-0.03, hr, hs / 2 + hr});
  return m;
}

ObjectModel Banana(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double bend = draw("bend_radius", 0.1, 0.16);
  const double arc = draw("arc_degrees", 90, 130) * kPi / 180;
  const double thick = draw("radius", 0.015, 0.02);
  std::vector<Eigen::Vector3d> path;
  std::vector<double> radii;
  for (int i = 0; i <= 16; ++i) {
    const double s = -arc / 2 + arc * i / 16;
    path.emplace_back(bend * std::sin(s), bend * (1 - std::cos(s)), thick);
    radii.push_back(thick *
                    (0.25 + 0.75 * std::pow(std::sin(kPi * i / 16), 0.6)));
  }
  AddPart(m, "peel", TubeMesh(path, radii, 10, true));
  // The tips: the caps and the rings beyond the second from each end.
  MarkPart(m, "tips",
           [tip = bend * std::sin(arc / 2 - arc / 16)](
               const Eigen::Vector3d& at, const Eigen::Vector3d&) {
             return std::abs(at.x()) > tip;
           });
  // On its side (the curve flat on the table), or rocking on its back.
  m.poses = {{"lying", kIdentity, kTopAcross},
             {"on_back", AxisAngle(Eigen::Vector3d::UnitX(), 90), kTopAcross}};
  m.grasp_region_O = Bounds(m.mesh);
  return m;
}

ObjectModel Apple(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double r = draw("radius", 0.035, 0.045);
  const double h = 2 * r * draw("height_over_diameter", 0.82, 0.95);
  const double dimple = draw("dimple_depth", 0.004, 0.009);
  Profile p = {{0, 0.003}};
  for (int i = 1; i < 12; ++i) {
    const double s = kPi * i / 12;
    const double taper = i < 6 ? 0.82 + 0.18 * i / 6.0 : 1.0;
    p.emplace_back(r * std::sin(s) * taper, 0.5 * h * (1 - std::cos(s)));
  }
  p.emplace_back(0.25 * r, h);
  p.emplace_back(0, h - dimple);
  AddPart(m, "skin", Lathe(p, kSegments));
  m.poses = {{"upright", kIdentity, kTopPinch},
             {"on_side", Toppled(), kTopPinch}};
  m.grasp_region_O = Bounds(m.mesh);
  return m;
}

ObjectModel Orange(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double r = draw("radius", 0.035, 0.05);
  const double flat = draw("height_over_width", 0.88, 0.96);
  AddPart(m, "peel",
          Transformed(EllipsoidMesh({r, r, r * flat}, 16, kSegments),
                      Eigen::Isometry3d(Eigen::Translation3d(0, 0, r * flat))));
  m.poses = {{"upright", kIdentity, kTopPinch},
             {"on_side", Toppled(), kTopPinch}};
  m.grasp_region_O = Bounds(m.mesh);
  return m;
}

ObjectModel Lemon(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double b = draw("radius", 0.025, 0.032);
  const double a = b * draw("length_over_width", 1.25, 1.5);
  AddPart(m, "peel",
          Transformed(EllipsoidMesh({b, b, a}, 16, kSegments),
                      Eigen::Isometry3d(Eigen::Translation3d(0, 0, a))));
  for (double z : {0.0, 2 * a}) {
    const double dir = z == 0.0 ? -1.0 : 1.0;
    AddPart(m, "tips",
            Lathe({{0, z + dir * 0.008},
                   {0.006, z - dir * 0.002},
                   {0, z - dir * 0.002}},
                  12));
  }
  // Lemons lie on their side; both poses roll about the long axis.
  m.poses = {{"lying", Toppled(), kTopPinch},
             {"lying_rolled",
              AxisAngle(Eigen::Vector3d::UnitZ(), 90) * Toppled(), kTopPinch}};
  m.grasp_region_O = Bounds(m.mesh);
  return m;
}

ObjectModel Pear(Rng& rng) {
  ObjectModel m;
  Drawer draw{rng, m};
  const double r1 = draw("base_radius", 0.03, 0.04);
  const double r2 = r1 * draw("top_over_base", 0.5, 0.65);
  const double h = r1 * draw("height_over_radius", 2.6, 3.2);
  Profile p = {{0, 0.002}};
  for (int i = 1; i <= 14; ++i) {
    const double z = h * i / 15.0;
    // A blend of a large sphere below and a small one above.
    const double lower =
        std::sqrt(std::max(0.0, r1 * r1 - (z - r1) * (z - r1)));
    const double zc = h - r2;
    const double upper =
        std::sqrt(std::max(0.0, r2 * r2 - (z - zc) * (z - zc)));
    const double w = std::clamp((z - r1) / (zc - r1), 0.0, 1.0);
    const double rad =
        z < r1 ? lower : (1 - w) * r1 + w * std::max(upper, 0.6 * r2);
    p.emplace_back(std::max(rad, 0.002), z);
  }
  p.emplace_back(0, h);
  AddPart(m, "skin", Lathe(p, kSegments));
  AddPart(m, "stem",
          TubeMesh({{0, 0, h - 0.002}, {0.004, 0, h + 0.015}}, {0.002, 0.0015},
                   6, true));
  m.poses = {{"upright", kIdentity, kTopPinch},
             {"toppled", Toppled(), kTopPinch}};
  m.grasp_region_O = Bounds(m.mesh);
  return m;
}

const std::map<std::string, Builder>& Builders() {
  static const auto* builders = new std::map<std::string, Builder>{
      {"apple", Apple},
      {"banana", Banana},
      {"book", Book},
      {"bottle", Bottle},
      {"bowl", Bowl},
      {"can", Can},
      {"cell_phone", CellPhone},
      {"cereal_box", CerealBox},
      {"cooking_pot", CookingPot},
      {"cup", Cup},
      {"fork", Fork},
      {"frying_pan", FryingPan},
      {"glass", Glass},
      {"hammer", Hammer},
      {"jar", Jar},
      {"knife", Knife},
      {"lemon", Lemon},
      {"marker", Marker},
      {"mug", Mug},
      {"orange", Orange},
      {"pear", Pear},
      {"plate", Plate},
      {"remote_control", RemoteControl},
      {"spoon", Spoon},
      {"teapot", Teapot},
      {"wine_glass", WineGlass},
  };
  return *builders;
}

}  // namespace

Eigen::Matrix3d AxisAngle(const Eigen::Vector3d& axis, double degrees) {
  return Eigen::AngleAxisd(degrees * kPi / 180.0, axis.normalized())
      .toRotationMatrix();
}

const std::vector<std::string>& HouseholdCategories() {
  static const auto* names = [] {
    auto* v = new std::vector<std::string>();
    for (const auto& [name, builder] : Builders()) v->push_back(name);
    return v;
  }();
  return *names;
}

StatusOr<ObjectModel> MakeHouseholdObject(const std::string& category,
                                          Rng& rng) {
  const auto it = Builders().find(category);
  if (it == Builders().end()) {
    return NotFoundError("unknown household category '" + category + "'");
  }
  ObjectModel model = it->second(rng);
  model.category = category;
  return model;
}

Eigen::Isometry3d RestingPose(const TriangleMesh& mesh_O,
                              const Eigen::Matrix3d& R_TO) {
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh_O.vertices) box.extend(R_TO * v);
  Eigen::Isometry3d X_TO = Eigen::Isometry3d::Identity();
  X_TO.linear() = R_TO;
  const Eigen::Vector3d c = box.center();
  X_TO.translation() = Eigen::Vector3d(-c.x(), -c.y(), -box.min().z());
  return X_TO;
}

}  // namespace engram::datagen
