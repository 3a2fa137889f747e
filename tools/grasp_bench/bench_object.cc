#include "tools/grasp_bench/bench_object.h"

#include <sys/stat.h>
#include <tiny_obj_loader.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <utility>

namespace engram::grasp_bench {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Walls of containers start a little above the table, on their base: only
// the base then touches the table (dozens of wall contacts would cost more
// than all the rest of the simulation).
constexpr double kWallStart = 0.003;

using Eigen::AngleAxisd;
using Eigen::Isometry3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

Isometry3d At(const Vector3d& p,
              const Quaterniond& q = Quaterniond::Identity()) {
  Isometry3d X = Isometry3d::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = p;
  return X;
}

Quaterniond AboutX(double angle) {
  return Quaterniond(AngleAxisd(angle, Vector3d::UnitX()));
}
Quaterniond AboutY(double angle) {
  return Quaterniond(AngleAxisd(angle, Vector3d::UnitY()));
}
Quaterniond AboutZ(double angle) {
  return Quaterniond(AngleAxisd(angle, Vector3d::UnitZ()));
}

CollisionPart Box(const Vector3d& half, const Isometry3d& X) {
  CollisionPart p;
  p.shape = PartShape::kBox;
  p.size = half;
  p.X_OP = X;
  return p;
}

CollisionPart Cylinder(double radius, double half_length, const Isometry3d& X) {
  CollisionPart p;
  p.shape = PartShape::kCylinder;
  p.size = Vector3d(radius, half_length, 0.0);
  p.X_OP = X;
  return p;
}

CollisionPart Capsule(double radius, double half_length, const Isometry3d& X) {
  CollisionPart p;
  p.shape = PartShape::kCapsule;
  p.size = Vector3d(radius, half_length, 0.0);
  p.X_OP = X;
  return p;
}

CollisionPart Sphere(double radius, const Vector3d& centre) {
  CollisionPart p;
  p.shape = PartShape::kSphere;
  p.size = Vector3d(radius, 0.0, 0.0);
  p.X_OP = At(centre);
  return p;
}

CollisionPart Ellipsoid(const Vector3d& radii, const Isometry3d& X) {
  CollisionPart p;
  p.shape = PartShape::kEllipsoid;
  p.size = radii;
  p.X_OP = X;
  return p;
}

// An upright cylinder standing on z = z0 up to z1.
CollisionPart UprightCylinder(double radius, double z0, double z1,
                              double x = 0.0, double y = 0.0) {
  return Cylinder(radius, 0.5 * (z1 - z0), At({x, y, 0.5 * (z0 + z1)}));
}

// A box with sides `dims`, base centred at (x, y, z0).
CollisionPart BaseBox(const Vector3d& dims, double z0 = 0.0, double x = 0.0,
                      double y = 0.0) {
  return Box(0.5 * dims, At({x, y, z0 + 0.5 * dims.z()}));
}

// A thin wall shaped like the side of a cone frustum (outer radius
// `r_bottom` at z0, `r_top` at z1), made of `segments` tilted boxes that
// overlap slightly so that no finger slips between them.
void AddWall(std::vector<CollisionPart>& parts, double r_bottom, double r_top,
             double z0, double z1, double thickness, int segments) {
  const double lean = std::atan2(r_top - r_bottom, z1 - z0);
  const double slant = std::hypot(r_top - r_bottom, z1 - z0);
  const double r_centre = 0.5 * (r_bottom + r_top) - 0.5 * thickness;
  const double half_width =
      std::max(r_bottom, r_top) * std::tan(kPi / segments) * 1.08;
  for (int i = 0; i < segments; ++i) {
    const double theta = 2.0 * kPi * i / segments;
    const Quaterniond q = AboutZ(theta) * AboutY(lean);
    parts.push_back(Box({0.5 * thickness, half_width, 0.5 * slant},
                        At({r_centre * std::cos(theta),
                            r_centre * std::sin(theta), 0.5 * (z0 + z1)},
                           q)));
  }
}

// A square-section handle on +x from the wall at radius `r`: two arms and
// an upright grip.
void AddHandle(std::vector<CollisionPart>& parts, double r, double z_low,
               double z_high, double reach, double section) {
  const double h = 0.5 * section;
  const double arm = 0.5 * (reach + section);
  parts.push_back(Box({arm, h, h}, At({r + arm - section, 0.0, z_high})));
  parts.push_back(Box({arm, h, h}, At({r + arm - section, 0.0, z_low})));
  parts.push_back(Box({h, h, 0.5 * (z_high - z_low) + h},
                      At({r + reach, 0.0, 0.5 * (z_low + z_high)})));
}

PoseSeed Seed(std::string name, const Quaterniond& q) {
  PoseSeed s;
  s.name = std::move(name);
  s.R_WO = q;
  return s;
}

std::vector<PoseSeed> Upright() {
  return {Seed("upright", Quaterniond::Identity())};
}
std::vector<PoseSeed> UprightAndLying() {
  return {Seed("upright", Quaterniond::Identity()),
          Seed("lying", AboutX(0.5 * kPi))};
}

BenchObject Make(int number, std::string name, double mass,
                 std::vector<CollisionPart> parts,
                 std::vector<PoseSeed> seeds) {
  BenchObject o;
  o.number = number;
  o.name = std::move(name);
  o.source = "generated";
  o.mass = mass;
  o.parts = std::move(parts);
  o.pose_seeds = std::move(seeds);
  return o;
}

BenchObject Mug(int number, std::string name, double radius, double height,
                double mass) {
  std::vector<CollisionPart> parts;
  AddWall(parts, radius, radius, kWallStart, height, 0.005, 16);
  parts.push_back(UprightCylinder(radius - 0.002, 0.0, 0.008));
  AddHandle(parts, radius, 0.25 * height, 0.8 * height, 0.026, 0.01);
  return Make(number, std::move(name), mass, std::move(parts), Upright());
}

BenchObject Cup(int number, std::string name, double r_bottom, double r_top,
                double height, double mass) {
  std::vector<CollisionPart> parts;
  AddWall(parts, r_bottom, r_top, kWallStart, height, 0.004, 16);
  parts.push_back(UprightCylinder(r_bottom - 0.002, 0.0, 0.007));
  return Make(number, std::move(name), mass, std::move(parts), Upright());
}

BenchObject Bowl(int number, std::string name, double r_bottom, double r_top,
                 double height, double mass, int segments) {
  std::vector<CollisionPart> parts;
  AddWall(parts, r_bottom, r_top, kWallStart, height, 0.005, segments);
  parts.push_back(UprightCylinder(r_bottom - 0.002, 0.0, 0.006));
  return Make(number, std::move(name), mass, std::move(parts), Upright());
}

// A plate on a foot ring: the rim overhangs the table, as on real plates.
BenchObject Plate(int number, std::string name, double radius, double foot,
                  double rim_height, double mass) {
  std::vector<CollisionPart> parts;
  parts.push_back(UprightCylinder(foot, 0.0, 0.008));
  const double flat = radius - 0.025;
  parts.push_back(UprightCylinder(flat, 0.008, 0.012));
  AddWall(parts, flat + 0.004, radius, 0.009, rim_height, 0.004, 24);
  return Make(number, std::move(name), mass, std::move(parts), Upright());
}

BenchObject Bottle(int number, std::string name, double radius, double height,
                   double neck_radius, double mass) {
  std::vector<CollisionPart> parts;
  const double shoulder = 0.8 * height;
  parts.push_back(UprightCylinder(radius, 0.0, shoulder));
  parts.push_back(Cylinder(0.5 * (radius + neck_radius), 0.5 * (0.1 * height),
                           At({0.0, 0.0, shoulder + 0.05 * height})));
  parts.push_back(UprightCylinder(neck_radius, 0.9 * height, height));
  return Make(number, std::move(name), mass, std::move(parts),
              UprightAndLying());
}

BenchObject FlatBottle(int number, std::string name, const Vector3d& body,
                       double cap_radius, double cap_height, double mass) {
  std::vector<CollisionPart> parts;
  parts.push_back(BaseBox(body));
  parts.push_back(UprightCylinder(cap_radius, body.z(), body.z() + cap_height,
                                  0.2 * body.x()));
  return Make(number, std::move(name), mass, std::move(parts),
              UprightAndLying());
}

BenchObject Can(int number, std::string name, double radius, double height,
                double mass) {
  std::vector<CollisionPart> parts;
  parts.push_back(UprightCylinder(radius, 0.0, height));
  return Make(number, std::move(name), mass, std::move(parts),
              UprightAndLying());
}

BenchObject BoxObject(int number, std::string name, const Vector3d& dims,
                      double mass, std::vector<PoseSeed> seeds) {
  return Make(number, std::move(name), mass, {BaseBox(dims)}, std::move(seeds));
}

// A toy piece made of unit cubes laid out in the xy plane.
BenchObject Pentomino(int number, std::string name,
                      const std::vector<std::pair<int, int>>& cells,
                      double cell, double thickness, double mass) {
  std::vector<CollisionPart> parts;
  for (const auto& [i, j] : cells) {
    parts.push_back(BaseBox({cell, cell, thickness}, 0.0, i * cell, j * cell));
  }
  return Make(number, std::move(name), mass, std::move(parts), Upright());
}

// A spoon: an elliptic bowl and a handle rising from it to rest on its tip.
BenchObject Spoon(int number) {
  std::vector<CollisionPart> parts;
  parts.push_back(Ellipsoid({0.03, 0.021, 0.009}, At({0.0, 0.0, 0.009})));
  const double length = 0.14;
  const double rise = 0.012;
  const double pitch = std::asin(rise / length);
  parts.push_back(
      Box({0.5 * length, 0.0075, 0.003},
          At({0.025 + 0.5 * length, 0.0, 0.004 + 0.5 * rise}, AboutY(-pitch))));
  return Make(number, "spoon", 0.045, std::move(parts), Upright());
}

BenchObject Knife(int number) {
  std::vector<CollisionPart> parts;
  parts.push_back(BaseBox({0.1, 0.02, 0.014}, 0.0, 0.05));
  parts.push_back(BaseBox({0.11, 0.022, 0.002}, 0.004, -0.055));
  return Make(number, "knife", 0.07, std::move(parts), Upright());
}

BenchObject Basket(int number) {
  const Vector3d dims(0.17, 0.12, 0.07);
  const double t = 0.005;
  std::vector<CollisionPart> parts;
  parts.push_back(BaseBox({dims.x(), dims.y(), t}));
  const double h = dims.z() - kWallStart;
  parts.push_back(BaseBox({t, dims.y(), h}, kWallStart, 0.5 * (dims.x() - t)));
  parts.push_back(BaseBox({t, dims.y(), h}, kWallStart, -0.5 * (dims.x() - t)));
  parts.push_back(
      BaseBox({dims.x(), t, h}, kWallStart, 0.0, 0.5 * (dims.y() - t)));
  parts.push_back(
      BaseBox({dims.x(), t, h}, kWallStart, 0.0, -0.5 * (dims.y() - t)));
  return Make(number, "basket", 0.3, std::move(parts), Upright());
}

BenchObject Fruit(int number, std::string name, const Vector3d& radii,
                  double mass) {
  std::vector<CollisionPart> parts;
  if (radii.x() == radii.y() && radii.y() == radii.z()) {
    parts.push_back(Sphere(radii.x(), {0.0, 0.0, radii.z()}));
  } else {
    parts.push_back(Ellipsoid(radii, At({0.0, 0.0, radii.z()})));
  }
  return Make(number, std::move(name), mass, std::move(parts), Upright());
}

BenchObject Jar(int number) {
  std::vector<CollisionPart> parts;
  parts.push_back(UprightCylinder(0.04, 0.0, 0.1));
  parts.push_back(UprightCylinder(0.043, 0.1, 0.115));
  return Make(number, "jar", 0.45, std::move(parts), UprightAndLying());
}

BenchObject Marker(int number) {
  std::vector<CollisionPart> parts;
  parts.push_back(
      Capsule(0.009, 0.06, At({0.0, 0.0, 0.009}, AboutY(0.5 * kPi))));
  return Make(number, "marker", 0.02, std::move(parts), Upright());
}

std::string ReadWholeFile(const std::string& path, bool* ok) {
  std::ifstream in(path, std::ios::binary);
  *ok = static_cast<bool>(in);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The value of `attribute="..."` in the first element `element` after
// position `from` of `xml`; empty when absent.
std::string AttributeAfter(const std::string& xml, const std::string& element,
                           const std::string& attribute, size_t from = 0) {
  const size_t at = xml.find("<" + element, from);
  if (at == std::string::npos) return "";
  const size_t end = xml.find('>', at);
  const std::string key = attribute + "=\"";
  const size_t k = xml.find(key, at);
  if (k == std::string::npos || k > end) return "";
  const size_t v = k + key.size();
  const size_t close = xml.find('"', v);
  if (close == std::string::npos) return "";
  return xml.substr(v, close - v);
}

bool IsFinitePositive(const Vector3d& v) {
  return v.allFinite() && (v.array() > 0.0).all();
}

}  // namespace

Status ValidateObject(const BenchObject& object) {
  const std::string who =
      "object " + std::to_string(object.number) + " (" + object.name + "): ";
  if (object.parts.empty()) return InvalidArgumentError(who + "parts is empty");
  for (size_t i = 0; i < object.parts.size(); ++i) {
    const CollisionPart& p = object.parts[i];
    const std::string field = "parts[" + std::to_string(i) + "]";
    if (p.shape == PartShape::kConvexHull) {
      if (p.hull_vertices_O.size() < 4) {
        return InvalidArgumentError(who + field +
                                    ".hull_vertices_O has fewer than 4 "
                                    "vertices");
      }
      Vector3d mean = Vector3d::Zero();
      for (const Vector3d& v : p.hull_vertices_O) {
        if (!v.allFinite()) {
          return InvalidArgumentError(who + field +
                                      ".hull_vertices_O has a non-finite "
                                      "vertex");
        }
        mean += v;
      }
      mean /= static_cast<double>(p.hull_vertices_O.size());
      Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
      for (const Vector3d& v : p.hull_vertices_O) {
        scatter += (v - mean) * (v - mean).transpose();
      }
      // Coplanar vertices span no volume (MuJoCo's qhull would refuse them
      // with a page of diagnostics): the smallest spread must be at least
      // 0.1 mm.
      const double n = static_cast<double>(p.hull_vertices_O.size());
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> spread(scatter / n);
      if (!(std::sqrt(std::max(0.0, spread.eigenvalues()(0))) >= 1e-4)) {
        return InvalidArgumentError(who + field +
                                    ".hull_vertices_O are (nearly) coplanar: "
                                    "the hull has no volume");
      }
      continue;
    }
    int used = 3;
    if (p.shape == PartShape::kSphere) used = 1;
    if (p.shape == PartShape::kCylinder || p.shape == PartShape::kCapsule) {
      used = 2;
    }
    bool size_ok = true;
    for (int k = 0; k < used; ++k) {
      size_ok = size_ok && std::isfinite(p.size[k]) && p.size[k] > 0.0;
    }
    if (!size_ok) {
      return InvalidArgumentError(who + field +
                                  ".size must be finite and positive");
    }
    if (!p.X_OP.matrix().allFinite()) {
      return InvalidArgumentError(who + field + ".X_OP is not finite");
    }
  }
  if (!(object.mass > 0.0) || !std::isfinite(object.mass)) {
    return InvalidArgumentError(who + "mass must be positive and finite");
  }
  if (object.pose_seeds.empty()) {
    return InvalidArgumentError(who + "pose_seeds is empty");
  }
  for (size_t i = 0; i < object.pose_seeds.size(); ++i) {
    const Quaterniond& q = object.pose_seeds[i].R_WO;
    if (!q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 1e-6) {
      return InvalidArgumentError(who + "pose_seeds[" + std::to_string(i) +
                                  "].R_WO is not a unit quaternion");
    }
  }
  return OkStatus();
}

std::vector<BenchObject> GeneratedObjects() {
  std::vector<BenchObject> objects;
  // 1 to 8: the objects taught in the two rounds. The paper's 1 to 8
  // include a cup, a dishwashing-liquid bottle, a spoon, a colander, a plate
  // and a pentomino; these are their counterparts, except that the plate is
  // number 21 here: a parallel jaw cannot hold a plate by its rim (in the
  // simulator every rim grasp slips, and a teacher cannot show a grasp that
  // does not work), so an apple takes its place.
  objects.push_back(Mug(1, "mug", 0.04, 0.095, 0.3));
  objects.push_back(
      FlatBottle(2, "dish_soap_bottle", {0.07, 0.045, 0.17}, 0.013, 0.03, 0.4));
  objects.push_back(Spoon(3));
  objects.push_back(Bowl(4, "colander", 0.05, 0.08, 0.07, 0.25, 20));
  objects.push_back(Fruit(5, "apple", {0.037, 0.037, 0.037}, 0.18));
  objects.push_back(
      BoxObject(6, "juice_box", {0.065, 0.04, 0.105}, 0.22, UprightAndLying()));
  objects.push_back(Can(7, "soda_can", 0.033, 0.122, 0.35));
  objects.push_back(Pentomino(8, "pentomino_l",
                              {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {0, 1}}, 0.02,
                              0.02, 0.03));
  // 9 to 24: untaught objects, counterparts and strangers of the taught
  // ones.
  objects.push_back(Basket(9));
  objects.push_back(Plate(10, "saucer", 0.075, 0.04, 0.022, 0.15));
  objects.push_back(Bottle(11, "water_bottle", 0.033, 0.21, 0.014, 0.5));
  objects.push_back(Cup(12, "paper_cup", 0.028, 0.037, 0.09, 0.02));
  objects.push_back(Jar(13));
  objects.push_back(Pentomino(14, "pentomino_t",
                              {{0, 0}, {1, 0}, {2, 0}, {1, 1}, {1, 2}}, 0.02,
                              0.02, 0.03));
  objects.push_back(Mug(15, "espresso_cup", 0.03, 0.06, 0.12));
  objects.push_back(
      FlatBottle(16, "shampoo_bottle", {0.06, 0.035, 0.15}, 0.011, 0.025, 0.3));
  objects.push_back(Cup(17, "glass", 0.03, 0.034, 0.12, 0.2));
  objects.push_back(Bowl(18, "small_bowl", 0.035, 0.06, 0.05, 0.15, 16));
  objects.push_back(Knife(19));
  objects.push_back(Marker(20));
  objects.push_back(Plate(21, "plate", 0.115, 0.06, 0.028, 0.35));
  objects.push_back(Fruit(22, "orange", {0.035, 0.035, 0.035}, 0.15));
  objects.push_back(Fruit(23, "lemon", {0.036, 0.026, 0.026}, 0.1));
  objects.push_back(
      BoxObject(24, "toy_cube", {0.057, 0.057, 0.057}, 0.1, Upright()));
  return objects;
}

const std::vector<std::string>& YcbObjectNames() {
  static const std::vector<std::string> names = {
      "YcbMasterChefCan", "YcbCrackerBox",    "YcbTomatoSoupCan",
      "YcbMustardBottle", "YcbPottedMeatCan", "YcbGelatinBox",
      "YcbChipsCan",      "YcbFoamBrick",     "YcbBanana",
      "YcbPear",          "YcbStrawberry",    "YcbTennisBall",
      "YcbHammer",        "YcbPowerDrill",    "YcbScissors",
      "YcbMediumClamp"};
  return names;
}

StatusOr<BenchObject> LoadYcbObject(const std::string& directory, int number) {
  const std::string obj_path = directory + "/collision_vhacd.obj";
  const std::string urdf_path = directory + "/model.urdf";
  struct stat st;
  if (stat(obj_path.c_str(), &st) != 0) {
    return NotFoundError("no such file: " + obj_path);
  }
  bool ok = false;
  const std::string urdf = ReadWholeFile(urdf_path, &ok);
  if (!ok) return NotFoundError("no such file: " + urdf_path);

  // The two URDF facts used: the collision mesh's scale and the mass.
  Vector3d scale(1.0, 1.0, 1.0);
  const size_t collision = urdf.find("<collision");
  if (collision != std::string::npos) {
    const std::string s = AttributeAfter(urdf, "mesh", "scale", collision);
    if (!s.empty()) {
      std::istringstream in(s);
      in >> scale.x() >> scale.y() >> scale.z();
      if (!in || !IsFinitePositive(scale)) {
        return InvalidArgumentError(urdf_path +
                                    ": collision mesh scale is not three "
                                    "positive numbers: '" +
                                    s + "'");
      }
    }
  }
  const std::string mass_text = AttributeAfter(urdf, "mass", "value");
  double mass = 0.0;
  {
    std::istringstream in(mass_text);
    in >> mass;
    if (mass_text.empty() || !in || !(mass > 0.0) || !std::isfinite(mass)) {
      return InvalidArgumentError(urdf_path +
                                  ": inertial mass is missing or not "
                                  "positive");
    }
  }

  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err,
                        obj_path.c_str(), directory.c_str(),
                        /*triangulate=*/false)) {
    return InvalidArgumentError(obj_path + ": " + err);
  }
  BenchObject object;
  object.number = number;
  const size_t slash = directory.find_last_of('/');
  object.name =
      slash == std::string::npos ? directory : directory.substr(slash + 1);
  object.source = "ycb";
  object.mass = mass;
  for (const tinyobj::shape_t& shape : shapes) {
    std::set<int> used;
    for (const tinyobj::index_t& index : shape.mesh.indices) {
      used.insert(index.vertex_index);
    }
    CollisionPart part;
    part.shape = PartShape::kConvexHull;
    for (int v : used) {
      if (v < 0 || 3 * static_cast<size_t>(v) + 2 >= attrib.vertices.size()) {
        return InvalidArgumentError(obj_path + ": shape '" + shape.name +
                                    "' has a vertex index out of range");
      }
      const size_t k = 3 * static_cast<size_t>(v);
      part.hull_vertices_O.push_back(Vector3d(attrib.vertices[k],
                                              attrib.vertices[k + 1],
                                              attrib.vertices[k + 2])
                                         .cwiseProduct(scale));
    }
    // Hulls too small to matter (V-HACD slivers) would only trouble the
    // inertia computation.
    if (part.hull_vertices_O.size() < 4) continue;
    BenchObject probe;
    probe.parts = {part};
    probe.pose_seeds = UprightAndLying();
    if (!ValidateObject(probe).ok()) continue;
    object.parts.push_back(std::move(part));
  }
  if (object.parts.empty()) {
    return InvalidArgumentError(obj_path + ": no convex part with volume");
  }
  object.pose_seeds = UprightAndLying();
  return object;
}

StatusOr<std::vector<BenchObject>> BenchmarkObjects(
    const std::string& ycb_root) {
  std::vector<BenchObject> objects = GeneratedObjects();
  int number = static_cast<int>(objects.size());
  for (const std::string& name : YcbObjectNames()) {
    ASSIGN_OR_RETURN(BenchObject o,
                     LoadYcbObject(ycb_root + "/" + name, ++number));
    objects.push_back(std::move(o));
  }
  return objects;
}

Eigen::AlignedBox3d PartBounds(const BenchObject& object) {
  Eigen::AlignedBox3d box;
  for (const CollisionPart& p : object.parts) {
    if (p.shape == PartShape::kConvexHull) {
      for (const Vector3d& v : p.hull_vertices_O) box.extend(v);
      continue;
    }
    Vector3d half = p.size;
    switch (p.shape) {
      case PartShape::kSphere:
        half = Vector3d::Constant(p.size.x());
        break;
      case PartShape::kCylinder:
        half = Vector3d(p.size.x(), p.size.x(), p.size.y());
        break;
      case PartShape::kCapsule:
        half = Vector3d(p.size.x(), p.size.x(), p.size.y() + p.size.x());
        break;
      default:
        break;
    }
    for (int c = 0; c < 8; ++c) {
      const Vector3d corner((c & 1) ? half.x() : -half.x(),
                            (c & 2) ? half.y() : -half.y(),
                            (c & 4) ? half.z() : -half.z());
      box.extend(p.X_OP * corner);
    }
  }
  return box;
}

}  // namespace engram::grasp_bench
