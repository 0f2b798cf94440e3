#include "tools/sim/objects.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace locomanip::sim {
namespace {

std::string N(double x) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.12g", x == 0.0 ? 0.0 : x);
  return buf;
}
std::string N3(double a, double b, double c) {
  return N(a) + " " + N(b) + " " + N(c);
}
std::string YawQuat(double yaw) {
  return N(std::cos(0.5 * yaw)) + " 0 0 " + N(std::sin(0.5 * yaw));
}
// A point given in a frame at `origin` (z = 0) turned by `yaw`, in the world.
Eigen::Vector3d Place(const std::array<double, 2>& origin, double yaw, double x, double y, double z) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {origin[0] + c * x - s * y, origin[1] + s * x + c * y, z};
}
std::string Box(const std::string& name, const Eigen::Vector3d& centre, const Eigen::Vector3d& half,
                const char* classes, const char* rgba) {
  return "      <geom" + (name.empty() ? std::string() : " name=\"" + name + "\"") + " type=\"box\" pos=\"" +
         N3(centre.x(), centre.y(), centre.z()) + "\" size=\"" + N3(half.x(), half.y(), half.z()) + "\" " +
         classes + " rgba=\"" + rgba + "\"/>\n";
}
// Collision classes (objects.hpp).
constexpr const char* kFreeObject = "contype=\"1\" conaffinity=\"0\"";
constexpr const char* kFurniture = "contype=\"2\" conaffinity=\"1\"";
constexpr const char* kVisual = "contype=\"0\" conaffinity=\"0\"";
// Solid box inertia about the centre, half sizes h: m (b² + c²) / 3.
std::string BoxInertial(double mass, const Eigen::Vector3d& centre, const Eigen::Vector3d& h) {
  return "      <inertial pos=\"" + N3(centre.x(), centre.y(), centre.z()) + "\" mass=\"" + N(mass) +
         "\" diaginertia=\"" +
         N3(mass * (h.y() * h.y() + h.z() * h.z()) / 3, mass * (h.x() * h.x() + h.z() * h.z()) / 3,
            mass * (h.x() * h.x() + h.y() * h.y()) / 3) +
         "\"/>\n";
}
std::string Weld(const std::string& name, const std::string& hand) {
  // Inactive, with MuJoCo's default relative pose: Objects::Step writes the hand-to-object pose into eq_data when it
  // activates the weld at a grasp.
  return "    <weld name=\"" + name + "_grip\" body1=\"" + hand + "\" body2=\"" + name +
         "\" active=\"false\" solref=\"0.01 1\"/>\n";
}
std::string Connect(const std::string& name, const std::string& hand, const Eigen::Vector3d& ee_in_hand) {
  return "    <connect name=\"" + name + "_grip\" body1=\"" + hand + "\" body2=\"" + name + "\" anchor=\"" +
         N3(ee_in_hand.x(), ee_in_hand.y(), ee_in_hand.z()) + "\" active=\"false\" solref=\"0.01 1\"/>\n";
}

// The door's geometry in its doorway frame (x: approach direction, y left, origin at the doorway centre on
// the floor): hinge axis at y = s·w/2 (s = +1 hinge on the left), the closed leaf from there towards −s·y.
struct DoorGeometry {
  double s = 1;     // hinge side
  double axis = 1;  // hinge axis z sign, so that a positive angle opens towards `opens`
  Eigen::Vector3d hinge;
};
DoorGeometry DoorFrame(const DoorSpec& d) {
  DoorGeometry g;
  g.s = d.hinge_side == DoorSide::kLeft ? 1.0 : -1.0;
  const double opens = d.opens == DoorOpens::kPush ? 1.0 : -1.0;
  // Turning the leaf direction (0, −s) by φ about +z gives (s sin φ, −s cos φ): φ = axis·θ opens towards
  // +x·opens when axis = opens·s.
  g.axis = opens * g.s;
  g.hinge = {0, g.s * 0.5 * d.width_m, 0};
  return g;
}

}  // namespace

ObjectsXml ObjectsMjcf(const ObjectsSpec& spec, const std::string& hand, const Eigen::Vector3d& ee_in_hand) {
  ObjectsXml out;
  std::string& w = out.worldbody;
  for (const BoxSpec& b : spec.boxes) {
    const Eigen::Vector3d h(b.half_size_m[0], b.half_size_m[1], b.half_size_m[2]);
    w += "    <body name=\"" + b.name + "\" pos=\"" +
         N3(b.position_m[0], b.position_m[1], b.position_m[2] + h.z()) + "\" quat=\"" + YawQuat(b.yaw_rad) +
         "\">\n      <freejoint name=\"" + b.name + "_free\"/>\n" +
         BoxInertial(b.mass_kg, Eigen::Vector3d::Zero(), h) + "      <geom name=\"" + b.name +
         "\" type=\"box\" size=\"" + N3(h.x(), h.y(), h.z()) + "\" friction=\"" + N(b.friction) +
         " 0.01 0.001\" " + kFreeObject + " rgba=\"0.85 0.45 0.1 1\"/>\n      <site name=\"" + b.name +
         "_grasp\" pos=\"0 0 " + N(h.z()) + "\" size=\"0.01\"/>\n    </body>\n";
    out.equality += Weld(b.name, hand);
  }
  for (const CupSpec& c : spec.cups) {
    Eigen::Vector3d bottom(c.position_m[0], c.position_m[1], c.position_m[2]);
    for (const DrawerSpec& d : spec.drawers) {
      if (d.name != c.in_drawer) continue;
      // On the drawer's bottom plate (top face at cavity bottom + 0.013), position_m from the drawer's
      // centre.
      const double depth = d.cabinet_size_m[0] - 0.03;
      bottom = Place(d.position_m, d.yaw_rad, 0.5 * depth + c.position_m[0], c.position_m[1],
                     d.cavity_z_m[0] + 0.0135);
    }
    const double m = c.mass_kg, r = c.radius_m, hh = 0.5 * c.height_m;
    const double ixx = m * (3 * r * r + c.height_m * c.height_m) / 12, izz = m * r * r / 2;  // solid cylinder
    w += "    <body name=\"" + c.name + "\" pos=\"" + N3(bottom.x(), bottom.y(), bottom.z() + hh) + "\">\n" +
         "      <freejoint name=\"" + c.name + "_free\"/>\n      <inertial pos=\"0 0 0\" mass=\"" + N(m) +
         "\" diaginertia=\"" + N3(ixx, ixx, izz) + "\"/>\n      <geom name=\"" + c.name +
         "\" type=\"cylinder\" size=\"" + N(r) + " " + N(hh) + "\" friction=\"" + N(c.friction) +
         " 0.01 0.001\" " + kFreeObject + " rgba=\"0.9 0.9 0.95 1\"/>\n      <site name=\"" + c.name +
         "_grasp\" pos=\"0 0 " + N(hh) + "\" size=\"0.01\"/>\n    </body>\n";
    out.equality += Weld(c.name, hand);
  }
  for (const TableSpec& t : spec.tables) {
    w += "    <body name=\"" + t.name + "\" pos=\"" + N3(t.position_m[0], t.position_m[1], 0) + "\" quat=\"" +
         YawQuat(t.yaw_rad) + "\">\n      <geom name=\"" + t.name + "\" type=\"box\" pos=\"0 0 " +
         N(0.5 * t.height_m) + "\" size=\"" + N3(t.half_size_m[0], t.half_size_m[1], 0.5 * t.height_m) +
         "\" friction=\"" + N(t.friction) + " 0.01 0.001\" rgba=\"0.55 0.4 0.25 1\"/>\n    </body>\n";
  }
  for (const DoorSpec& d : spec.doors) {
    const DoorGeometry g = DoorFrame(d);
    const double wd = d.width_m, H = d.height_m, t = d.thickness_m, s = g.s;
    w += "    <body name=\"" + d.name + "_frame\" pos=\"" + N3(d.position_m[0], d.position_m[1], 0) +
         "\" quat=\"" + YawQuat(d.yaw_rad) + "\">\n";
    // Posts clear of the swinging leaf (its corner sweeps ~2 cm around the axis) and a lintel above it.
    const double post = 0.03, gap = 0.03, top = H + 0.03;
    w += Box("", {0, s * (0.5 * wd + gap + post), 0.5 * top}, {0.04, post, 0.5 * top}, kFurniture,
             "0.5 0.5 0.55 1");
    w += Box("", {0, -s * (0.5 * wd + gap + post), 0.5 * top}, {0.04, post, 0.5 * top}, kFurniture,
             "0.5 0.5 0.55 1");
    w += Box("", {0, 0, top + 0.03}, {0.04, 0.5 * wd + gap + 2 * post, 0.03}, kFurniture, "0.5 0.5 0.55 1");
    // The leaf on its hinge, 1 cm above the floor; the handle on the approach side (−x), `inset` from the
    // free edge.
    const double leaf_w = wd - 0.01;
    const Eigen::Vector3d leaf_c(0, -s * (0.005 + 0.5 * leaf_w), 0.01 + 0.5 * H);
    const Eigen::Vector3d leaf_h(0.5 * t, 0.5 * leaf_w, 0.5 * H);
    const Eigen::Vector3d handle(-(0.5 * t + 0.04), -s * (wd - d.handle_inset_m), d.handle_height_m);
    w += "      <body name=\"" + d.name + "\" pos=\"" + N3(g.hinge.x(), g.hinge.y(), 0) +
         "\">\n        <joint name=\"" + d.name + "_hinge\" type=\"hinge\" axis=\"0 0 " + N(g.axis) +
         "\" range=\"0 " + N(d.max_angle_rad) + "\" damping=\"" + N(d.hinge_damping) + "\" frictionloss=\"" +
         N(d.latch_torque_nm) + "\"/>\n" + BoxInertial(d.mass_kg, leaf_c, leaf_h) +
         Box(d.name, leaf_c, leaf_h, kFurniture, "0.75 0.6 0.4 1") +
         "      <geom type=\"capsule\" fromto=\"" + N3(handle.x(), handle.y(), handle.z() - 0.05) + " " +
         N3(handle.x(), handle.y(), handle.z() + 0.05) + "\" size=\"0.012\" " + kVisual +
         " rgba=\"0.8 0.8 0.8 1\"/>\n      <geom type=\"capsule\" fromto=\"" +
         N3(-0.5 * t, handle.y(), handle.z()) + " " + N3(handle.x(), handle.y(), handle.z()) +
         "\" size=\"0.008\" " + kVisual + " rgba=\"0.8 0.8 0.8 1\"/>\n      <site name=\"" + d.name +
         "_handle\" pos=\"" + N3(handle.x(), handle.y(), handle.z()) +
         "\" size=\"0.01\"/>\n      </body>\n    </body>\n";
    out.equality += Connect(d.name, hand, ee_in_hand);
  }
  for (const DrawerSpec& d : spec.drawers) {
    const double D = d.cabinet_size_m[0], W = d.cabinet_size_m[1], Hc = d.cabinet_size_m[2];
    const double zb = d.cavity_z_m[0], zt = d.cavity_z_m[1], wall = 0.02;
    w += "    <body name=\"" + d.name + "_cabinet\" pos=\"" + N3(d.position_m[0], d.position_m[1], 0) +
         "\" quat=\"" + YawQuat(d.yaw_rad) + "\">\n";
    const char* wood = "0.45 0.35 0.3 1";
    w += Box("", {0.5 * D, 0, 0.5 * zb}, {0.5 * D, 0.5 * W, 0.5 * zb}, kFurniture, wood);  // plinth
    w +=
        Box("", {0.5 * D, 0, 0.5 * (zt + Hc)}, {0.5 * D, 0.5 * W, 0.5 * (Hc - zt)}, kFurniture, wood);  // top
    for (double side : {-1.0, 1.0})
      w += Box("", {0.5 * D, side * (0.5 * W - 0.5 * wall), 0.5 * (zb + zt)},
               {0.5 * D, 0.5 * wall, 0.5 * (zt - zb)}, kFurniture, wood);
    w += Box("", {D - 0.5 * wall, 0, 0.5 * (zb + zt)}, {0.5 * wall, 0.5 * W, 0.5 * (zt - zb)}, kFurniture,
             wood);
    // The drawer: a front panel covering the opening, a bottom plate and low walls, sliding out along −x.
    const double depth = D - 0.03, inner = 0.5 * W - wall - 0.005, rim = 0.06;
    const double mass = d.mass_kg;
    w += "      <body name=\"" + d.name + "\" pos=\"0 0 0\">\n        <joint name=\"" + d.name +
         "_slide\" type=\"slide\" axis=\"-1 0 0\" range=\"0 " + N(d.travel_m) + "\" damping=\"" +
         N(d.slide_damping) + "\" frictionloss=\"" + N(d.slide_friction_n) + "\"/>\n" +
         BoxInertial(mass, {0.5 * depth, 0, zb + 0.03}, {0.5 * depth, inner, 0.03});
    const char* front = "0.6 0.5 0.4 1";
    w += Box(d.name, {-0.01, 0, 0.5 * (zb + zt)}, {0.01, 0.5 * W, 0.5 * (zt - zb)}, kFurniture, front);
    w += Box("", {0.5 * depth, 0, zb + 0.008}, {0.5 * depth, inner, 0.005}, kFurniture, front);
    for (double side : {-1.0, 1.0})
      w += Box("", {0.5 * depth, side * (inner - 0.005), zb + 0.013 + 0.5 * rim},
               {0.5 * depth, 0.005, 0.5 * rim}, kFurniture, front);
    w += Box("", {depth - 0.005, 0, zb + 0.013 + 0.5 * rim}, {0.005, inner, 0.5 * rim}, kFurniture, front);
    const double hx = -0.06, hz = d.handle_height_m;
    w += "      <geom type=\"capsule\" fromto=\"" + N3(hx, -0.06, hz) + " " + N3(hx, 0.06, hz) +
         "\" size=\"0.012\" " + kVisual + " rgba=\"0.8 0.8 0.8 1\"/>\n";
    for (double side : {-1.0, 1.0})
      w += "      <geom type=\"capsule\" fromto=\"" + N3(-0.02, side * 0.06, hz) + " " +
           N3(hx, side * 0.06, hz) + "\" size=\"0.008\" " + kVisual + " rgba=\"0.8 0.8 0.8 1\"/>\n";
    w += "      <site name=\"" + d.name + "_handle\" pos=\"" + N3(hx, 0, hz) +
         "\" size=\"0.01\"/>\n      </body>\n";
    w += "    </body>\n";
    out.equality += Connect(d.name, hand, ee_in_hand);
  }
  return out;
}

Objects::Objects(const mjModel* m, const ObjectsSpec& spec, int trunk_body, int hand_body, int ee_site)
    : capture_distance_(spec.capture_distance_m),
      hand_body_(hand_body),
      ee_site_(ee_site),
      trunk_body_(trunk_body) {
  auto id = [m](mjtObj type, const std::string& name) {
    const int i = mj_name2id(m, type, name.c_str());
    if (i < 0) throw std::runtime_error("simulator scene: object part '" + name + "' missing");
    return i;
  };
  auto graspable = [&](Kind kind, const std::string& name, const std::string& site) {
    Item it;
    it.kind = kind;
    it.name = name;
    it.body = id(mjOBJ_BODY, name);
    it.grasp_site = id(mjOBJ_SITE, site);
    it.eq = id(mjOBJ_EQUALITY, name + "_grip");
    return it;
  };
  for (const BoxSpec& b : spec.boxes) {
    items_.push_back(graspable(Kind::kBox, b.name, b.name + "_grasp"));
    items_.back().height = b.half_size_m[2];  // centre above the bottom face
  }
  for (const CupSpec& c : spec.cups) {
    items_.push_back(graspable(Kind::kCup, c.name, c.name + "_grasp"));
    items_.back().height = 0.5 * c.height_m;
  }
  for (const DoorSpec& d : spec.doors) {
    Item it = graspable(Kind::kDoor, d.name, d.name + "_handle");
    const int j = id(mjOBJ_JOINT, d.name + "_hinge");
    it.qpos = m->jnt_qposadr[j];
    it.dof = m->jnt_dofadr[j];
    it.latch_torque = d.latch_torque_nm;
    it.hinge_friction = d.hinge_friction_nm;
    it.latch_travel = d.latch_travel_rad;
    it.half_width = 0.5 * d.width_m;
    it.origin = {d.position_m[0], d.position_m[1]};
    it.yaw = d.yaw_rad;
    items_.push_back(it);
  }
  for (const DrawerSpec& d : spec.drawers) {
    Item it = graspable(Kind::kDrawer, d.name, d.name + "_handle");
    const int j = id(mjOBJ_JOINT, d.name + "_slide");
    it.qpos = m->jnt_qposadr[j];
    it.dof = m->jnt_dofadr[j];
    items_.push_back(it);
  }
  for (const TableSpec& t : spec.tables) {
    Item it;
    it.kind = Kind::kTable;
    it.name = t.name;
    it.body = id(mjOBJ_BODY, t.name);
    it.origin = {t.position_m[0], t.position_m[1]};
    it.yaw = t.yaw_rad;
    it.half_size = {t.half_size_m[0], t.half_size_m[1]};
    it.height = t.height_m;
    items_.push_back(it);
  }
}

const char* Objects::held_name() const noexcept {
  return held_ >= 0 ? items_[static_cast<std::size_t>(held_)].name.c_str() : nullptr;
}

void Objects::Step(mjModel* m, const mjData* d, double gripper_fraction) noexcept {
  const bool closed = gripper_fraction > 0.5;
  const mjtNum* ee = d->site_xpos + 3 * ee_site_;
  if (closed && !closed_ && held_ < 0) {
    // The gripper just closed: take the nearest grasp point within the capture distance.
    int best = -1;
    double nearest_d2 = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < items_.size(); ++i) {
      if (items_[i].grasp_site < 0) continue;
      const mjtNum* g = d->site_xpos + 3 * items_[i].grasp_site;
      const double d2 =
          (g[0] - ee[0]) * (g[0] - ee[0]) + (g[1] - ee[1]) * (g[1] - ee[1]) + (g[2] - ee[2]) * (g[2] - ee[2]);
      if (d2 < nearest_d2) {
        nearest_d2 = d2;
        best = d2 <= capture_distance_ * capture_distance_ ? static_cast<int>(i) : -1;
      }
    }
    last_attempt_distance_ = std::sqrt(nearest_d2);
    if (best < 0) {
      ++misses_;
    } else {
      Item& it = items_[static_cast<std::size_t>(best)];
      mjtNum* data = m->eq_data + mjNEQDATA * it.eq;
      const mjtNum* p2 = d->xpos + 3 * it.body;
      if (m->eq_type[it.eq] == mjEQ_WELD) {
        const mjtNum* p1 = d->xpos + 3 * hand_body_;
        // Weld (MuJoCo 2.2.2 layout): data[0:3] anchor in body 2, data[3:6] that point in body 1, data[6:10]
        // the relative orientation q1⁻¹ q2; anchor at body 2's origin, so the current pose is kept exactly.
        mjtNum rel[3] = {p2[0] - p1[0], p2[1] - p1[1], p2[2] - p1[2]};
        mjtNum q1inv[4];
        data[0] = data[1] = data[2] = 0;
        mju_mulMatTVec(data + 3, d->xmat + 9 * hand_body_, rel, 3, 3);
        mju_negQuat(q1inv, d->xquat + 4 * hand_body_);
        mju_mulQuat(data + 6, q1inv, d->xquat + 4 * it.body);
      } else {
        // Connect: data[0:3] anchor in body 1 (the end-effector site, fixed in the XML), data[3:6] the same
        // point in body 2 now, so the hand holds the handle where it is.
        const mjtNum rel[3] = {ee[0] - p2[0], ee[1] - p2[1], ee[2] - p2[2]};
        mju_mulMatTVec(data + 3, d->xmat + 9 * it.body, rel, 3, 3);
      }
      m->eq_active[it.eq] = 1;
      held_ = best;
      ++it.grasps;
      ++grasps_;
    }
  } else if (!closed && held_ >= 0) {
    m->eq_active[items_[static_cast<std::size_t>(held_)].eq] = 0;
    held_ = -1;
    ++releases_;
  }
  closed_ = closed;

  const mjtNum* base = d->xpos + 3 * trunk_body_;
  for (Item& it : items_) {
    if (it.kind == Kind::kDoor) {
      const double angle = d->qpos[it.qpos];
      const bool latched = angle < it.latch_travel;
      m->dof_frictionloss[it.dof] = latched ? it.latch_torque : it.hinge_friction;
      it.released = it.released || !latched;
      it.value_max = std::max(it.value_max, angle);
      // The trunk in the doorway frame: x past the door plane, y across the doorway.
      const double c = std::cos(it.yaw), s = std::sin(it.yaw);
      const double dx = base[0] - it.origin.x(), dy = base[1] - it.origin.y();
      const double x = c * dx + s * dy, y = -s * dx + c * dy;
      if (std::abs(y) < it.half_width) it.past_frame_max = std::max(it.past_frame_max, x);
    } else if (it.kind == Kind::kDrawer) {
      it.value_max = std::max(it.value_max, d->qpos[it.qpos]);
    }
  }
}

double Objects::JointValue(const mjData* d, const std::string& name) const {
  for (const Item& it : items_)
    if (it.name == name && it.qpos >= 0) return d->qpos[it.qpos];
  return std::numeric_limits<double>::quiet_NaN();
}

bool Objects::latched(const std::string& door) const {
  for (const Item& it : items_)
    if (it.name == door && it.kind == Kind::kDoor) return !it.released;
  return false;
}

std::vector<SummaryField> Objects::SummaryFields(const mjData* d) const {
  std::vector<SummaryField> f;
  if (items_.empty()) return f;
  auto num = [](double v) { return record::JsonNumber(v, 6); };  // 6 significant digits, as always
  auto boolean = [](bool b) { return record::Json(b); };
  f.emplace_back("grasps", record::Json(grasps_));
  f.emplace_back("releases", record::Json(releases_));
  f.emplace_back("grasp_misses", record::Json(misses_));
  f.emplace_back("grasp_last_distance_m", num(last_attempt_distance_));
  f.emplace_back("held_at_end", held_ >= 0 ? record::Json(items_[static_cast<std::size_t>(held_)].name)
                                           : record::Json(nullptr));
  for (std::size_t i = 0; i < items_.size(); ++i) {
    const Item& it = items_[i];
    const bool held = static_cast<int>(i) == held_;
    if (it.kind == Kind::kBox || it.kind == Kind::kCup) {
      const mjtNum* p = d->xpos + 3 * it.body;
      f.emplace_back(it.name + "_final_position_m", record::Json::array({num(p[0]), num(p[1]), num(p[2])}));
      f.emplace_back(it.name + "_final_height_m", num(p[2]));
      f.emplace_back(it.name + "_grasps", record::Json(it.grasps));
      f.emplace_back(it.name + "_held_at_end", boolean(held));
      // On a table: released, its centre over a table top and its centre at resting height above that top
      // (within 2 cm; an object lying on its side fails this).
      std::string table_name;
      for (const Item& t : items_) {
        if (t.kind != Kind::kTable || held) continue;
        const double c = std::cos(t.yaw), s = std::sin(t.yaw);
        const double dx = p[0] - t.origin.x(), dy = p[1] - t.origin.y();
        const double x = c * dx + s * dy, y = -s * dx + c * dy;
        if (std::abs(x) <= t.half_size.x() && std::abs(y) <= t.half_size.y() &&
            std::abs(p[2] - it.height - t.height) < 0.02)
          table_name = t.name;
      }
      f.emplace_back(it.name + "_on_table", boolean(!table_name.empty()));
    } else if (it.kind == Kind::kDoor) {
      f.emplace_back(it.name + "_grasps", record::Json(it.grasps));
      f.emplace_back(it.name + "_angle_max_rad", num(it.value_max));
      f.emplace_back(it.name + "_angle_final_rad", num(d->qpos[it.qpos]));
      f.emplace_back(it.name + "_latch_released", boolean(it.released));
      f.emplace_back(it.name + "_base_past_frame_m",
                     it.past_frame_max > -1e8 ? num(it.past_frame_max) : record::Json(nullptr));
    } else if (it.kind == Kind::kDrawer) {
      f.emplace_back(it.name + "_grasps", record::Json(it.grasps));
      f.emplace_back(it.name + "_opening_max_m", num(it.value_max));
      f.emplace_back(it.name + "_opening_final_m", num(d->qpos[it.qpos]));
    }
  }
  return f;
}

}  // namespace locomanip::sim
