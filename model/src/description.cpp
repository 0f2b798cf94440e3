// YAML → RobotDescription with validation. yaml-cpp 0.7 reports syntax errors with line and column but says
// only "bad conversion" on a missing key or a wrong type, so every lookup here goes through Reader, which
// checks presence and type itself and names file, line, key path, value and expectation (platform.md,
// "yaml-cpp 0.7").
#include "locomanip/model/description.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

namespace locomanip::model {
namespace {

std::string Render(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "(nothing)";
  YAML::Emitter out;
  out << YAML::Flow << node;
  std::string s = out.c_str();
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return "'" + s + "'";
}

// A node together with the key path that leads to it, for error messages.
struct Field {
  YAML::Node node;
  std::string path;
};

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const Field& f, const std::string& got, const std::string& expected) const {
    std::ostringstream msg;
    const YAML::Mark mark = f.node.Mark();
    msg << source_;
    if (mark.line >= 0) msg << ":" << (mark.line + 1);
    msg << ": " << (f.path.empty() ? "(top level)" : f.path) << ": got " << got << ", expected " << expected;
    throw DescriptionError(msg.str());
  }
  [[noreturn]] void Fail(const Field& f, const std::string& expected) const {
    Fail(f, Render(f.node), expected);
  }

  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  void ExpectMap(const Field& f) const {
    if (!f.node.IsMap()) Fail(f, "a mapping");
  }

  // Rejects keys outside `allowed` (typos would otherwise be silently ignored).
  void OnlyKeys(const Field& f, std::initializer_list<const char*> allowed) const {
    ExpectMap(f);
    for (const auto& kv : f.node) {
      // A list or mapping as a key would throw yaml-cpp's TypedBadConversion past every caller.
      if (!kv.first.IsScalar()) Fail(Field{kv.first, f.path}, "a key that is not a plain name", "keys that are names");
      const std::string key = kv.first.Scalar();
      bool ok = false;
      for (const char* a : allowed) ok = ok || key == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        Fail(Field{kv.first, Join(f.path, key)}, "unknown key '" + key + "'", "one of: " + list);
      }
    }
  }

  Field Required(const Field& parent, const std::string& key) const {
    ExpectMap(parent);
    YAML::Node child = parent.node[key];
    if (!child.IsDefined())
      Fail(Field{parent.node, Join(parent.path, key)}, "a missing key", "key '" + key + "'");
    return Field{child, Join(parent.path, key)};
  }
  bool Has(const Field& parent, const std::string& key) const {
    ExpectMap(parent);
    return parent.node[key].IsDefined();
  }
  Field Optional(const Field& parent, const std::string& key) const {
    return Field{parent.node[key], Join(parent.path, key)};
  }

  // A number, or an angle written with pi: "pi", "-pi/2", "3*pi/4", "0.5*pi".
  double Number(const Field& f) const {
    if (!f.node.IsScalar()) Fail(f, "a number");
    const std::string s = f.node.Scalar();
    double value = 0.0;
    if (ParseNumber(s, &value)) return value;
    Fail(f, "a number (or a multiple of pi such as -pi/2)");
  }
  double Number(const Field& parent, const std::string& key) const { return Number(Required(parent, key)); }
  double Number(const Field& parent, const std::string& key, double fallback) const {
    return Has(parent, key) ? Number(Required(parent, key)) : fallback;
  }
  double Positive(const Field& f) const {
    const double v = Number(f);
    if (!(v > 0.0)) Fail(f, "a number > 0");
    return v;
  }
  double NonNegative(const Field& f) const {
    const double v = Number(f);
    if (!(v >= 0.0)) Fail(f, "a number >= 0");
    return v;
  }

  std::vector<double> Numbers(const Field& f, std::size_t min_size, std::size_t max_size) const {
    const std::string expect = min_size == max_size ? "a list of " + std::to_string(min_size) + " numbers"
                                                    : "a list of " + std::to_string(min_size) + " to " +
                                                          std::to_string(max_size) + " numbers";
    if (!f.node.IsSequence() || f.node.size() < min_size || f.node.size() > max_size) Fail(f, expect);
    std::vector<double> out;
    for (std::size_t i = 0; i < f.node.size(); ++i) {
      out.push_back(Number(Field{f.node[i], f.path + "[" + std::to_string(i) + "]"}));
    }
    return out;
  }
  Eigen::Vector3d Vec3(const Field& f) const {
    const auto v = Numbers(f, 3, 3);
    return {v[0], v[1], v[2]};
  }

  std::string String(const Field& f) const {
    if (!f.node.IsScalar() || f.node.Scalar().empty()) Fail(f, "a non-empty string");
    return f.node.Scalar();
  }
  std::string String(const Field& parent, const std::string& key) const {
    return String(Required(parent, key));
  }

  bool Bool(const Field& f) const {
    if (f.node.IsScalar()) {
      const std::string s = f.node.Scalar();
      if (s == "true") return true;
      if (s == "false") return false;
    }
    Fail(f, "true or false");
  }

  Field Sequence(const Field& f) const {
    if (!f.node.IsSequence()) Fail(f, "a list");
    return f;
  }
  Field Item(const Field& seq, std::size_t i) const {
    return Field{seq.node[i], seq.path + "[" + std::to_string(i) + "]"};
  }

  // Rotation from exactly one of quat (w, x, y, z) or rpy (URDF fixed-axis roll-pitch-yaw: R = Rz(y) Ry(p)
  // Rx(r)).
  Eigen::Matrix3d Rotation(const Field& parent) const {
    const bool has_quat = Has(parent, "quat"), has_rpy = Has(parent, "rpy");
    if (has_quat && has_rpy) Fail(Required(parent, "rpy"), "both quat and rpy", "only one of quat or rpy");
    if (has_quat) {
      const Field f = Required(parent, "quat");
      const auto q = Numbers(f, 4, 4);
      Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
      if (quat.norm() < 1e-9) Fail(f, "a quaternion with non-zero norm");
      return quat.normalized().toRotationMatrix();
    }
    if (has_rpy) {
      const Eigen::Vector3d rpy = Vec3(Required(parent, "rpy"));
      return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
              Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
              Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
    }
    return Eigen::Matrix3d::Identity();
  }

 private:
  static bool ParseDouble(const std::string& s, double* out) {
    if (s.empty()) return false;
    char* end = nullptr;
    *out = std::strtod(s.c_str(), &end);
    return end == s.c_str() + s.size() && std::isfinite(*out);
  }
  static bool ParseNumber(std::string s, double* out) {
    if (ParseDouble(s, out)) return true;
    s.erase(std::remove(s.begin(), s.end(), ' '), s.end());
    const auto at = s.find("pi");
    if (at == std::string::npos) return false;
    std::string coef = s.substr(0, at), den = s.substr(at + 2);
    double c = 1.0, d = 1.0;
    if (coef == "-") {
      c = -1.0;
    } else if (!coef.empty()) {
      if (coef.back() != '*' || !ParseDouble(coef.substr(0, coef.size() - 1), &c)) return false;
    }
    if (!den.empty()) {
      if (den.front() != '/' || !ParseDouble(den.substr(1), &d) || d == 0.0) return false;
    }
    *out = c * M_PI / d;
    return true;
  }

  std::string source_;
};

Inertial ReadInertial(const Reader& r, const Field& f) {
  r.OnlyKeys(f, {"mass", "pos", "diaginertia", "quat", "fullinertia"});
  Inertial in;
  in.mass = r.Positive(r.Required(f, "mass"));
  in.com = r.Has(f, "pos") ? r.Vec3(r.Required(f, "pos")) : Eigen::Vector3d::Zero();
  const bool diag = r.Has(f, "diaginertia"), full = r.Has(f, "fullinertia");
  if (diag == full) r.Fail(f, "exactly one of diaginertia (+ optional quat) or fullinertia");
  if (diag) {
    const Field d = r.Required(f, "diaginertia");
    const Eigen::Vector3d p = r.Vec3(d);
    if ((p.array() <= 0.0).any()) r.Fail(d, "three principal moments > 0");
    const Eigen::Matrix3d R = r.Rotation(f);
    in.inertia = R * p.asDiagonal() * R.transpose();
  } else {
    if (r.Has(f, "quat")) r.Fail(r.Required(f, "quat"), "quat only together with diaginertia");
    const Field ff = r.Required(f, "fullinertia");
    const auto v = r.Numbers(ff, 6, 6);  // MJCF order: ixx iyy izz ixy ixz iyz
    in.inertia << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
  }
  // MuJoCo's compiler rejects inertias that are not positive definite or violate the triangle inequality.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(in.inertia);
  const Eigen::Vector3d ev = eig.eigenvalues();
  if (ev.minCoeff() <= 0.0 || ev(0) + ev(1) < ev(2) * (1.0 - 1e-12)) {
    r.Fail(f,
           "principal moments " + std::to_string(ev(0)) + ", " + std::to_string(ev(1)) + ", " +
               std::to_string(ev(2)),
           "a positive definite inertia satisfying the triangle inequality A + B >= C");
  }
  return in;
}

ActuatorType ReadActuator(const Reader& r, const Field& f) {
  const std::string s = r.String(f);
  if (s == "none") return ActuatorType::kNone;
  if (s == "motor") return ActuatorType::kMotor;
  if (s == "position") return ActuatorType::kPosition;
  r.Fail(f, "one of none, motor, position");
}

JointDescription ReadJoint(const Reader& r, const Field& f) {
  r.OnlyKeys(f, {"name", "type", "axis", "range", "effort", "velocity", "armature", "damping", "frictionloss",
                 "actuator", "kp", "lock_at"});
  JointDescription j;
  const Field type = r.Required(f, "type");
  const std::string t = r.String(type);
  if (t == "free") {
    j.type = JointType::kFree;
  } else if (t == "hinge") {
    j.type = JointType::kHinge;
  } else {
    r.Fail(type, "one of free, hinge (a body without 'joint' is welded to its parent)");
  }
  j.name = r.String(f, "name");
  if (j.type == JointType::kFree) return j;
  const Field axis = r.Required(f, "axis");
  j.axis = r.Vec3(axis);
  if (j.axis.norm() < 1e-9) r.Fail(axis, "a non-zero axis");
  j.axis.normalize();
  if (r.Has(f, "range")) {
    const Field range = r.Required(f, "range");
    const auto v = r.Numbers(range, 2, 2);
    if (!(v[0] < v[1])) r.Fail(range, "lower < upper");
    j.limited = true;
    j.lower = v[0];
    j.upper = v[1];
  }
  j.effort = r.Positive(r.Required(f, "effort"));
  j.velocity = r.Positive(r.Required(f, "velocity"));
  j.armature = r.NonNegative(r.Required(f, "armature"));
  j.damping = r.NonNegative(r.Required(f, "damping"));
  j.frictionloss = r.NonNegative(r.Required(f, "frictionloss"));
  j.actuator = ReadActuator(r, r.Required(f, "actuator"));
  if (j.actuator == ActuatorType::kPosition) j.kp = r.Positive(r.Required(f, "kp"));
  if (r.Has(f, "lock_at")) {
    const Field lock = r.Required(f, "lock_at");
    j.lock_at = r.Number(lock);
    if (j.limited && (j.lock_at < j.lower || j.lock_at > j.upper)) r.Fail(lock, "a value inside range");
  }
  return j;
}

GeomDescription ReadGeom(const Reader& r, const Field& f) {
  r.OnlyKeys(f, {"name", "type", "size", "pos", "quat", "rpy", "collide", "rgba"});
  GeomDescription g;
  if (r.Has(f, "name")) g.name = r.String(f, "name");
  const Field type = r.Required(f, "type");
  const std::string t = r.String(type);
  std::size_t n = 0;
  if (t == "sphere") {
    g.type = GeomType::kSphere, n = 1;
  } else if (t == "capsule") {
    g.type = GeomType::kCapsule, n = 2;
  } else if (t == "cylinder") {
    g.type = GeomType::kCylinder, n = 2;
  } else if (t == "box") {
    g.type = GeomType::kBox, n = 3;
  } else {
    r.Fail(type, "one of sphere, capsule, cylinder, box");
  }
  const Field size = r.Required(f, "size");
  g.size = r.Numbers(size, n, n);
  for (double s : g.size) {
    if (!(s > 0.0)) r.Fail(size, "sizes > 0");
  }
  if (r.Has(f, "pos")) g.pos = r.Vec3(r.Required(f, "pos"));
  g.R = r.Rotation(f);
  if (r.Has(f, "collide")) g.collide = r.Bool(r.Required(f, "collide"));
  if (r.Has(f, "rgba")) {
    const auto c = r.Numbers(r.Required(f, "rgba"), 4, 4);
    g.rgba = {c[0], c[1], c[2], c[3]};
  }
  return g;
}

int BodyRef(const Reader& r, const RobotDescription& d, const Field& f) {
  const std::string name = r.String(f);
  const int b = d.FindBody(name);
  if (b < 0) r.Fail(f, "the name of a body declared in 'bodies'");
  return b;
}

int JointRef(const Reader& r, const RobotDescription& d, const Field& f, JointType type) {
  const std::string name = r.String(f);
  for (std::size_t i = 0; i < d.bodies.size(); ++i) {
    if (d.bodies[i].joint.type == type && d.bodies[i].joint.name == name) return static_cast<int>(i);
  }
  r.Fail(f, type == JointType::kHinge ? "the name of a hinge joint declared in 'bodies'" : "a joint name");
}

bool HasSite(const RobotDescription& d, const std::string& name, int body = -1) {
  for (std::size_t b = 0; b < d.bodies.size(); ++b) {
    if (body >= 0 && static_cast<int>(b) != body) continue;
    for (const auto& s : d.bodies[b].sites) {
      if (s.name == name) return true;
    }
  }
  return false;
}

SiteDescription ReadSite(const Reader& r, const Field& sf, std::set<std::string>& site_names) {
  r.OnlyKeys(sf, {"name", "pos", "quat", "rpy"});
  SiteDescription s;
  const Field sname = r.Required(sf, "name");
  s.name = r.String(sname);
  if (!site_names.insert(s.name).second) r.Fail(sname, "a unique site name");
  if (r.Has(sf, "pos")) s.pos = r.Vec3(r.Required(sf, "pos"));
  s.R = r.Rotation(sf);
  return s;
}

// One entry of 'bodies', checked against the bodies before it (d.bodies): its parent must be on the path to
// the previous body. Joint and site names must be unique over the whole list (joint_names, site_names).
BodyDescription ReadBody(const Reader& r, const RobotDescription& d, const Field& bf,
                         std::set<std::string>& joint_names, std::set<std::string>& site_names) {
  r.OnlyKeys(bf, {"name", "parent", "pos", "quat", "rpy", "inertial", "joint", "geoms", "sites"});
  BodyDescription b;
  const Field name = r.Required(bf, "name");
  b.name = r.String(name);
  if (b.name == "world" || d.FindBody(b.name) >= 0) r.Fail(name, "a unique body name other than 'world'");
  const Field parent = r.Required(bf, "parent");
  const std::string parent_name = r.String(parent);
  if (parent_name == "world") {
    b.parent = -1;
  } else {
    b.parent = d.FindBody(parent_name);
    if (b.parent < 0) r.Fail(parent, "'world' or the name of a body listed earlier");
  }
  // Depth-first order (each subtree contiguous) makes this list the MuJoCo body order of the nested MJCF,
  // so the controller model's dof order equals MuJoCo's qvel order.
  if (b.parent >= 0 && !d.InSubtree(static_cast<int>(d.bodies.size()) - 1, b.parent)) {
    r.Fail(parent, "a parent on the path to the previous body (bodies listed depth first)");
  }
  if (r.Has(bf, "pos")) b.pos = r.Vec3(r.Required(bf, "pos"));
  b.R = r.Rotation(bf);
  b.inertial = ReadInertial(r, r.Required(bf, "inertial"));
  if (r.Has(bf, "joint")) {
    const Field jf = r.Required(bf, "joint");
    b.joint = ReadJoint(r, jf);
    if (!joint_names.insert(b.joint.name).second) r.Fail(r.Required(jf, "name"), "a unique joint name");
  }
  const bool is_root = b.parent < 0;
  if (is_root != (b.joint.type == JointType::kFree)) {
    r.Fail(bf, "exactly one body, the one whose parent is 'world', with a joint of type free");
  }
  if (r.Has(bf, "geoms")) {
    const Field gs = r.Sequence(r.Required(bf, "geoms"));
    for (std::size_t k = 0; k < gs.node.size(); ++k) b.geoms.push_back(ReadGeom(r, r.Item(gs, k)));
  }
  if (r.Has(bf, "sites")) {
    const Field ss = r.Sequence(r.Required(bf, "sites"));
    for (std::size_t k = 0; k < ss.node.size(); ++k)
      b.sites.push_back(ReadSite(r, r.Item(ss, k), site_names));
  }
  return b;
}

// Bodies, parents first, exactly one root. Names of bodies, joints and sites must be unique. Returns the
// field (later checks name it).
Field ReadBodies(const Reader& r, const Field& root, RobotDescription& d) {
  const Field bodies = r.Sequence(r.Required(root, "bodies"));
  std::set<std::string> joint_names, site_names;
  for (std::size_t i = 0; i < bodies.node.size(); ++i)
    d.bodies.push_back(ReadBody(r, d, r.Item(bodies, i), joint_names, site_names));
  int roots = 0;
  for (const auto& b : d.bodies) roots += b.parent < 0 ? 1 : 0;
  if (roots != 1)
    r.Fail(bodies, std::to_string(roots) + " root bodies", "exactly one body with parent 'world'");
  return bodies;
}

// Legs: 12 hinge joints in Unitree SDK order; feet: one on each calf body, in the same leg order.
void ReadLegsAndFeet(const Reader& r, const Field& root, RobotDescription& d) {
  const Field legs = r.Required(root, "legs");
  if (!legs.node.IsSequence() || legs.node.size() != 12) {
    r.Fail(legs, "12 hinge joint names in SDK order FR, FL, RR, RL x (hip, thigh, calf)");
  }
  for (std::size_t i = 0; i < 12; ++i)
    d.leg_joint_bodies[i] = JointRef(r, d, r.Item(legs, i), JointType::kHinge);

  const Field feet = r.Required(root, "feet");
  if (!feet.node.IsSequence() || feet.node.size() != 4) r.Fail(feet, "4 feet in SDK order FR, FL, RR, RL");
  for (std::size_t i = 0; i < 4; ++i) {
    const Field ff = r.Item(feet, i);
    r.OnlyKeys(ff, {"name", "body", "pos", "radius"});
    FootDescription& foot = d.feet[i];
    foot.name = r.String(ff, "name");
    const Field body = r.Required(ff, "body");
    foot.body = BodyRef(r, d, body);
    if (foot.body != d.leg_joint_bodies[3 * i + 2]) r.Fail(body, "the calf body of leg " + std::to_string(i));
    foot.pos = r.Vec3(r.Required(ff, "pos"));
    foot.radius = r.Positive(r.Required(ff, "radius"));
  }
}

void ReadFootContact(const Reader& r, const Field& root, RobotDescription& d) {
  const Field fc = r.Required(root, "foot_contact");
  r.OnlyKeys(fc, {"condim", "friction", "priority", "solimp"});
  const Field condim = r.Required(fc, "condim");
  d.foot_contact.condim = static_cast<int>(r.Number(condim));
  if (d.foot_contact.condim != 1 && d.foot_contact.condim != 3 && d.foot_contact.condim != 4 &&
      d.foot_contact.condim != 6) {
    r.Fail(condim, "1, 3, 4 or 6");
  }
  d.foot_contact.friction = r.Vec3(r.Required(fc, "friction"));
  d.foot_contact.priority = static_cast<int>(r.Number(fc, "priority", 0.0));
  if (r.Has(fc, "solimp")) d.foot_contact.solimp = r.Numbers(r.Required(fc, "solimp"), 3, 5);
}

// arm.finger_couplings (optional): a finger joint without actuator following another finger joint.
void ReadFingerCouplings(const Reader& r, const Field& arm, RobotDescription& d) {
  if (!r.Has(arm, "finger_couplings")) return;
  const Field cs = r.Sequence(r.Required(arm, "finger_couplings"));
  for (std::size_t i = 0; i < cs.node.size(); ++i) {
    const Field cf = r.Item(cs, i);
    r.OnlyKeys(cf, {"joint", "leader", "ratio"});
    FingerCoupling c;
    const Field cj = r.Required(cf, "joint");
    c.joint = JointRef(r, d, cj, JointType::kHinge);
    c.leader = JointRef(r, d, r.Required(cf, "leader"), JointType::kHinge);
    if (!d.IsFingerBody(c.joint) || !d.IsFingerBody(c.leader)) r.Fail(cf, "two finger joints");
    if (d.bodies[c.joint].joint.actuator != ActuatorType::kNone)
      r.Fail(cj, "a finger joint without actuator");
    c.ratio = r.Number(cf, "ratio", 1.0);
    d.arm.couplings.push_back(c);
  }
}

// Arm: the welded base body, 4 hinge joints, finger joints, end-effector site.
void ReadArm(const Reader& r, const Field& root, RobotDescription& d) {
  const Field arm = r.Required(root, "arm");
  r.OnlyKeys(arm, {"base_body", "joints", "fingers", "finger_couplings", "end_effector_site"});
  const Field base = r.Required(arm, "base_body");
  d.arm.base_body = BodyRef(r, d, base);
  if (d.bodies[d.arm.base_body].joint.type != JointType::kFixed || d.bodies[d.arm.base_body].parent < 0) {
    r.Fail(base, "a body welded to the trunk (no joint)");
  }
  const Field aj = r.Required(arm, "joints");
  if (!aj.node.IsSequence() || aj.node.size() != 4) r.Fail(aj, "4 hinge joint names, arm joint 1 to 4");
  for (std::size_t i = 0; i < 4; ++i) {
    const Field jf = r.Item(aj, i);
    d.arm.joint_bodies[i] = JointRef(r, d, jf, JointType::kHinge);
    if (!d.InSubtree(d.arm.joint_bodies[i], d.arm.base_body))
      r.Fail(jf, "a joint inside the arm base subtree");
  }
  const Field fingers = r.Sequence(r.Required(arm, "fingers"));
  for (std::size_t i = 0; i < fingers.node.size(); ++i) {
    const Field jf = r.Item(fingers, i);
    const int b = JointRef(r, d, jf, JointType::kHinge);
    if (!d.InSubtree(b, d.arm.joint_bodies[3]))
      r.Fail(jf, "a joint in the subtree of arm joint 4 (the hand)");
    d.arm.finger_bodies.push_back(b);
  }
  ReadFingerCouplings(r, arm, d);
  const Field ee = r.Required(arm, "end_effector_site");
  d.arm.end_effector_site = r.String(ee);
  if (!HasSite(d, d.arm.end_effector_site, d.arm.joint_bodies[3]))
    r.Fail(ee, "a site on the arm joint 4 body");
}

// Every hinge is a leg joint, an arm joint or a finger; nothing else would have a place in the ordering.
void CheckHingeRoles(const Reader& r, const Field& bodies, const RobotDescription& d) {
  for (std::size_t b = 0; b < d.bodies.size(); ++b) {
    if (d.bodies[b].joint.type != JointType::kHinge) continue;
    const int bi = static_cast<int>(b);
    bool known = d.IsFingerBody(bi);
    for (int l : d.leg_joint_bodies) known = known || l == bi;
    for (int a : d.arm.joint_bodies) known = known || a == bi;
    if (!known)
      r.Fail(bodies, "hinge joint '" + d.bodies[b].joint.name + "' in no role",
             "legs, arm.joints or arm.fingers");
  }
}

// The nominal pose: base position, leg and arm joint angles, each inside its joint's range.
void ReadNominal(const Reader& r, const Field& root, RobotDescription& d) {
  const Field nominal = r.Required(root, "nominal");
  r.OnlyKeys(nominal, {"base_pos", "legs", "arm"});
  d.nominal.base_pos = r.Vec3(r.Required(nominal, "base_pos"));
  const Field nl = r.Required(nominal, "legs");
  const auto leg_q = r.Numbers(nl, 12, 12);
  const Field na = r.Required(nominal, "arm");
  const auto arm_q = r.Numbers(na, 4, 4);
  for (int i = 0; i < 12; ++i) {
    const JointDescription& j = d.bodies[d.leg_joint_bodies[i]].joint;
    if (j.limited && (leg_q[i] < j.lower || leg_q[i] > j.upper)) {
      r.Fail(r.Item(nl, i), "a value inside the range of " + j.name);
    }
    d.nominal.leg_q[i] = leg_q[i];
  }
  for (int i = 0; i < 4; ++i) {
    const JointDescription& j = d.bodies[d.arm.joint_bodies[i]].joint;
    if (j.limited && (arm_q[i] < j.lower || arm_q[i] > j.upper)) {
      r.Fail(r.Item(na, i), "a value inside the range of " + j.name);
    }
    d.nominal.arm_q[i] = arm_q[i];
  }
}

// The whole file, section by section in the order of the schema (an error names the first offending key).
RobotDescription Parse(const YAML::Node& root_node, const std::string& source) {
  const Reader r(source);
  const Field root{root_node, ""};
  r.OnlyKeys(root, {"schema_version", "name", "gravity", "timestep", "bodies", "legs", "feet", "foot_contact",
                    "imu_site", "arm", "nominal"});
  RobotDescription d;
  d.source = source;
  const Field version = r.Required(root, "schema_version");
  if (r.Number(version) != 1.0) r.Fail(version, "1");
  d.name = r.String(root, "name");
  d.gravity = r.Vec3(r.Required(root, "gravity"));
  d.timestep = r.Positive(r.Required(root, "timestep"));
  const Field bodies = ReadBodies(r, root, d);
  ReadLegsAndFeet(r, root, d);
  ReadFootContact(r, root, d);
  const Field imu = r.Required(root, "imu_site");
  d.imu_site = r.String(imu);
  if (!HasSite(d, d.imu_site)) r.Fail(imu, "the name of a site declared in 'bodies'");
  ReadArm(r, root, d);
  CheckHingeRoles(r, bodies, d);
  ReadNominal(r, root, d);
  return d;
}

}  // namespace

int RobotDescription::FindBody(const std::string& body_name) const {
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    if (bodies[i].name == body_name) return static_cast<int>(i);
  }
  return -1;
}

bool RobotDescription::IsFingerBody(int body) const {
  for (int f : arm.finger_bodies) {
    if (f == body) return true;
  }
  return false;
}

bool RobotDescription::InSubtree(int body, int root) const {
  for (int b = body; b >= 0; b = bodies[b].parent) {
    if (b == root) return true;
  }
  return false;
}

double RobotDescription::TotalMass() const {
  double m = 0.0;
  for (const auto& b : bodies) m += b.inertial.mass;
  return m;
}

double RobotDescription::SubtreeMass(int root) const {
  double m = 0.0;
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    if (InSubtree(static_cast<int>(b), root)) m += bodies[b].inertial.mass;
  }
  return m;
}

RobotDescription ParseRobotDescription(const std::string& yaml_text, const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw DescriptionError(source_name + ":" + std::to_string(e.mark.line + 1) + ":" +
                           std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
  return Parse(root, source_name);
}

void SetArmArmature(RobotDescription& description, const std::array<double, 4>& armature) {
  for (std::size_t k = 0; k < 4; ++k) {
    const int body = description.arm.joint_bodies[k];
    if (body < 0 || body >= static_cast<int>(description.bodies.size()))
      throw DescriptionError(description.source + ": the arm has no joint " + std::to_string(k + 1));
    description.bodies[static_cast<std::size_t>(body)].joint.armature = armature[k];
  }
}

RobotDescription LoadRobotDescription(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw DescriptionError(path + ": cannot open the robot description file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseRobotDescription(text.str(), path);
}

std::string DefaultRobotDescriptionPath() {
  if (const char* env = std::getenv("LOCOMANIP_ROBOT_DESCRIPTION"); env != nullptr && *env != '\0')
    return env;
  // The source tree when running from a build directory; the installed copy (cmake --install, the .deb) otherwise.
  if (std::ifstream(LOCOMANIP_MODEL_DEFAULT_DESCRIPTION).good()) return LOCOMANIP_MODEL_DEFAULT_DESCRIPTION;
  return "/etc/locomanip/robot/go2_kinova.yaml";
}

}  // namespace locomanip::model
