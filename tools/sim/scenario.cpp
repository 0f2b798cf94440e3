#include "tools/sim/scenario.hpp"

#include <cctype>
#include <cmath>

#include "config/loader/config_node.hpp"

namespace locomanip::sim {
namespace {

using config::ConfigNode;

// A [min, max] pair inside [lo, hi] with min <= max.
std::array<double, 2> ReadRange(const ConfigNode& parent, const char* key, std::array<double, 2> fallback,
                                double lo, double hi) {
  const auto n = parent.Optional(key);
  if (!n) return fallback;
  const std::vector<double> v = n->AsDoubleVector(2);
  if (v[0] > v[1] || v[0] < lo || v[1] > hi) {
    n->Fail("range [" + std::to_string(v[0]) + ", " + std::to_string(v[1]) + "] is not valid",
            "[min, max] with " + std::to_string(lo) + " <= min <= max <= " + std::to_string(hi));
  }
  return {v[0], v[1]};
}

template <std::size_t N>
std::array<double, N> ReadVector(const ConfigNode& n) {
  const std::vector<double> v = n.AsDoubleVector(N);
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = v[i];
  return out;
}

BlockTerrainSpec ReadBlocks(const ConfigNode& n) {
  BlockTerrainSpec b;
  b.count = static_cast<int>(n.GetInt("count", b.count, 0, 500));
  b.height_m = ReadRange(n, "height_m", b.height_m, 0.001, 0.5);
  b.width_m = ReadRange(n, "width_m", b.width_m, 0.01, 10.0);
  b.length_m = ReadRange(n, "length_m", b.length_m, 0.01, 50.0);
  b.region_x_m = ReadRange(n, "region_x_m", b.region_x_m, -100.0, 100.0);
  b.region_y_m = ReadRange(n, "region_y_m", b.region_y_m, -100.0, 100.0);
  if (auto l = n.Optional("layout"))
    b.layout = l->AsEnum({"across", "along"}) == "along" ? BlockLayout::kAlong : BlockLayout::kAcross;
  b.max_yaw_rad = n.GetDouble("max_yaw_rad", b.max_yaw_rad, 0.0, 3.15);
  n.CheckNoUnknownKeys();
  return b;
}

PayloadSpec ReadPayload(const ConfigNode& n) {
  PayloadSpec p;
  p.mass_kg = n.Required("mass_kg").AsDouble(0.0, 20.0, /*min_exclusive=*/true);
  if (auto o = n.Optional("offset_m")) p.offset_m = ReadVector<3>(*o);
  p.size_m = n.GetDouble("size_m", p.size_m, 0.005, 0.3);
  n.CheckNoUnknownKeys();
  return p;
}

PushSpec ReadPush(const ConfigNode& n) {
  PushSpec p;
  p.force_n = ReadVector<3>(n.Required("force_n"));
  if (auto pt = n.Optional("point"))
    p.point = pt->AsEnum({"trunk", "end_effector"}) == "trunk" ? PushPoint::kTrunk : PushPoint::kEndEffector;
  p.start_s = n.Required("start_s").AsDouble(0.0);
  p.duration_s = n.Required("duration_s").AsDouble(0.0, 1e6, /*min_exclusive=*/true);
  n.CheckNoUnknownKeys();
  return p;
}

CartSpec ReadCart(const ConfigNode& n) {
  CartSpec c;
  c.mass_kg = n.GetDouble("mass_kg", c.mass_kg, 0.1, 200.0);
  c.payload_kg = n.GetDouble("payload_kg", c.payload_kg, 0.0, 200.0);
  if (auto s = n.Optional("half_size_m")) {
    c.half_size_m = ReadVector<3>(*s);
    for (double h : c.half_size_m)
      if (h <= 0.01 || h > 2.0)
        s->Fail("a half size is outside (0.01, 2] m", "three half sizes in (0.01, 2] m");
  }
  c.wheel_radius_m = n.GetDouble("wheel_radius_m", c.wheel_radius_m, 0.01, 0.5);
  c.wheel_friction = n.GetDouble("wheel_friction", c.wheel_friction, 0.0, 2.0);
  c.distance_m = n.GetDouble("distance_m", c.distance_m, 0.3, 5.0);
  c.attached = n.GetBool("attached", c.attached);
  n.CheckNoUnknownKeys();
  return c;
}

// A vector of N values, each in [lo, hi].
template <std::size_t N>
std::array<double, N> ReadBounded(const ConfigNode& parent, const char* key, std::array<double, N> fallback,
                                  double lo, double hi) {
  const auto n = parent.Optional(key);
  if (!n) return fallback;
  const std::array<double, N> v = ReadVector<N>(*n);
  for (double x : v)
    if (!(x >= lo && x <= hi))
      n->Fail("an element is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
              std::to_string(N) + " values in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

// Positions of objects: within 50 m of the origin; heights from the floor to 3 m.
constexpr double kFar = 50.0;

BoxSpec ReadBox(const ConfigNode& n) {
  BoxSpec b;
  b.name = n.GetString("name", b.name);
  b.half_size_m = ReadBounded<3>(n, "half_size_m", b.half_size_m, 0.01, 0.5);
  b.mass_kg = n.GetDouble("mass_kg", b.mass_kg, 0.01, 20.0);
  if (auto p = n.Optional("position_m")) {
    const std::vector<double> v = p->AsDoubleVector();
    if (v.size() != 2 && v.size() != 3)
      p->Fail("list has " + std::to_string(v.size()) + " elements",
              "[x, y] (on the floor) or [x, y, z] (bottom face height)");
    b.position_m = {v[0], v[1], v.size() == 3 ? v[2] : 0.0};
    if (std::abs(v[0]) > kFar || std::abs(v[1]) > kFar || b.position_m[2] < 0 || b.position_m[2] > 3)
      p->Fail("position outside the scene", "|x|, |y| <= 50 m and 0 <= z <= 3 m");
  }
  b.yaw_rad = n.GetDouble("yaw_rad", b.yaw_rad, -3.15, 3.15);
  b.friction = n.GetDouble("friction", b.friction, 0.1, 2.0);
  n.CheckNoUnknownKeys();
  return b;
}

CupSpec ReadCup(const ConfigNode& n) {
  CupSpec c;
  c.name = n.GetString("name", c.name);
  c.radius_m = n.GetDouble("radius_m", c.radius_m, 0.01, 0.2);
  c.height_m = n.GetDouble("height_m", c.height_m, 0.02, 0.4);
  c.mass_kg = n.GetDouble("mass_kg", c.mass_kg, 0.01, 5.0);
  c.in_drawer = n.GetString("in_drawer", "");
  if (auto p = n.Optional("position_m")) {
    const std::vector<double> v = p->AsDoubleVector();
    if (v.size() != 2 && v.size() != 3)
      p->Fail("list has " + std::to_string(v.size()) + " elements",
              "[x, y] or [x, y, z] (bottom height; not with in_drawer)");
    if (v.size() == 3 && !c.in_drawer.empty())
      p->Fail("a height given for a cup in a drawer", "[x, y] from the drawer centre");
    c.position_m = {v[0], v[1], v.size() == 3 ? v[2] : 0.0};
  }
  c.friction = n.GetDouble("friction", c.friction, 0.1, 2.0);
  n.CheckNoUnknownKeys();
  return c;
}

TableSpec ReadTable(const ConfigNode& n) {
  TableSpec t;
  t.name = n.GetString("name", t.name);
  t.half_size_m = ReadBounded<2>(n, "half_size_m", t.half_size_m, 0.02, 3.0);
  t.height_m = n.GetDouble("height_m", t.height_m, 0.01, 1.5);
  t.position_m = ReadBounded<2>(n, "position_m", t.position_m, -kFar, kFar);
  t.yaw_rad = n.GetDouble("yaw_rad", t.yaw_rad, -3.15, 3.15);
  t.friction = n.GetDouble("friction", t.friction, 0.1, 2.0);
  n.CheckNoUnknownKeys();
  return t;
}

DoorSpec ReadDoor(const ConfigNode& n) {
  DoorSpec d;
  d.name = n.GetString("name", d.name);
  d.position_m = ReadBounded<2>(n, "position_m", d.position_m, -kFar, kFar);
  d.yaw_rad = n.GetDouble("yaw_rad", d.yaw_rad, -3.15, 3.15);
  d.width_m = n.GetDouble("width_m", d.width_m, 0.2, 2.0);
  d.height_m = n.GetDouble("height_m", d.height_m, 0.2, 3.0);
  d.thickness_m = n.GetDouble("thickness_m", d.thickness_m, 0.005, 0.1);
  d.mass_kg = n.GetDouble("mass_kg", d.mass_kg, 0.1, 100.0);
  if (auto h = n.Optional("hinge_side"))
    d.hinge_side = h->AsEnum({"left", "right"}) == "left" ? DoorSide::kLeft : DoorSide::kRight;
  if (auto o = n.Optional("opens"))
    d.opens = o->AsEnum({"push", "pull"}) == "push" ? DoorOpens::kPush : DoorOpens::kPull;
  d.hinge_damping = n.GetDouble("hinge_damping", d.hinge_damping, 0.0, 100.0);
  d.hinge_friction_nm = n.GetDouble("hinge_friction_nm", d.hinge_friction_nm, 0.0, 100.0);
  d.latch_torque_nm = n.GetDouble("latch_torque_nm", d.latch_torque_nm, 0.0, 200.0);
  d.latch_travel_rad = n.GetDouble("latch_travel_rad", d.latch_travel_rad, 0.005, 0.5);
  d.max_angle_rad = n.GetDouble("max_angle_rad", d.max_angle_rad, 0.1, 3.1);
  d.handle_height_m = n.GetDouble("handle_height_m", d.handle_height_m, 0.05, 3.0);
  d.handle_inset_m = n.GetDouble("handle_inset_m", d.handle_inset_m, 0.02, 1.0);
  if (d.handle_height_m > d.height_m)
    n.Required("handle_height_m").Fail("handle above the door", "handle_height_m <= height_m");
  if (d.handle_inset_m >= d.width_m)
    n.Required("handle_inset_m").Fail("handle outside the leaf", "handle_inset_m < width_m");
  if (d.latch_travel_rad >= d.max_angle_rad)
    n.Required("latch_travel_rad")
        .Fail("latch travel beyond the door stop", "latch_travel_rad < max_angle_rad");
  n.CheckNoUnknownKeys();
  return d;
}

DrawerSpec ReadDrawer(const ConfigNode& n) {
  DrawerSpec d;
  d.name = n.GetString("name", d.name);
  d.position_m = ReadBounded<2>(n, "position_m", d.position_m, -kFar, kFar);
  d.yaw_rad = n.GetDouble("yaw_rad", d.yaw_rad, -3.15, 3.15);
  d.cabinet_size_m = ReadBounded<3>(n, "cabinet_size_m", d.cabinet_size_m, 0.1, 3.0);
  d.cavity_z_m = ReadRange(n, "cavity_z_m", d.cavity_z_m, 0.02, 3.0);
  d.mass_kg = n.GetDouble("mass_kg", d.mass_kg, 0.1, 50.0);
  d.slide_friction_n = n.GetDouble("slide_friction_n", d.slide_friction_n, 0.0, 200.0);
  d.slide_damping = n.GetDouble("slide_damping", d.slide_damping, 0.0, 500.0);
  d.travel_m = n.GetDouble("travel_m", d.travel_m, 0.05, 1.0);
  d.handle_height_m = n.GetDouble("handle_height_m", d.handle_height_m, 0.02, 3.0);
  // The cavity needs walls around it: 2 cm of cabinet above it and on each side, a drawer at least 4 cm deep.
  if (d.cavity_z_m[1] + 0.02 > d.cabinet_size_m[2] || d.cavity_z_m[1] - d.cavity_z_m[0] < 0.04)
    n.Required("cavity_z_m")
        .Fail("the cavity does not fit the cabinet",
              "cavity top + 0.02 m <= cabinet height and a cavity at least 0.04 m high");
  if (d.travel_m > d.cabinet_size_m[0] - 0.04)
    n.Required("travel_m").Fail("the drawer would leave the cabinet", "travel_m <= cabinet depth - 0.04 m");
  if (d.handle_height_m < d.cavity_z_m[0] || d.handle_height_m > d.cavity_z_m[1])
    n.Required("handle_height_m")
        .Fail("handle outside the drawer front", "cavity_z_m[0] <= handle_height_m <= cavity_z_m[1]");
  n.CheckNoUnknownKeys();
  return d;
}

ObjectsSpec ReadObjects(const ConfigNode& list) {
  ObjectsSpec o;
  std::vector<std::string> names;
  for (const ConfigNode& item : list.Items()) {
    const std::string type = item.Required("type").AsEnum({"box", "cup", "table", "door", "drawer"});
    std::string name;
    if (type == "box") name = o.boxes.emplace_back(ReadBox(item)).name;
    if (type == "cup") name = o.cups.emplace_back(ReadCup(item)).name;
    if (type == "table") name = o.tables.emplace_back(ReadTable(item)).name;
    if (type == "door") name = o.doors.emplace_back(ReadDoor(item)).name;
    if (type == "drawer") name = o.drawers.emplace_back(ReadDrawer(item)).name;
    // Names become MuJoCo body names and summary key prefixes.
    bool ok = !name.empty();
    for (char c : name) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
    if (!ok)
      item.Required("name").Fail("name \"" + name + "\" is not an identifier", "letters, digits and _");
    for (const std::string& other : names)
      if (other == name)
        item.Required("type").Fail("a second object named \"" + name + "\"", "unique names (set name:)");
    names.push_back(name);
  }
  for (std::size_t i = 0; i < o.cups.size(); ++i) {
    const CupSpec& c = o.cups[i];
    if (c.in_drawer.empty()) continue;
    bool found = false;
    for (const DrawerSpec& d : o.drawers) found = found || d.name == c.in_drawer;
    if (!found) {
      for (const ConfigNode& item : list.Items())
        if (item.Has("in_drawer") && item.Required("in_drawer").AsString() == c.in_drawer)
          item.Required("in_drawer")
              .Fail("no drawer named \"" + c.in_drawer + "\"", "the name of a drawer in objects");
    }
  }
  return o;
}

InitialSpec ReadInitial(const ConfigNode& n) {
  InitialSpec s;
  if (auto p = n.Optional("pose"))
    s.pose = p->AsEnum({"standing", "lying"}) == "lying" ? InitialPose::kLying : InitialPose::kStanding;
  if (auto b = n.Optional("base_position_m")) {
    const std::vector<double> v = b->AsDoubleVector();
    if (v.size() != 2 && v.size() != 3)
      b->Fail("list has " + std::to_string(v.size()) + " elements", "[x, y] (height computed) or [x, y, z]");
    s.base_xy_m = {v[0], v[1]};
    if (v.size() == 3) s.base_z_m = v[2];
  }
  if (auto r = n.Optional("base_rpy_rad")) s.base_rpy_rad = ReadVector<3>(*r);
  if (auto q = n.Optional("leg_q")) s.leg_q = ReadVector<12>(*q);
  if (auto q = n.Optional("arm_q")) s.arm_q = ReadVector<4>(*q);
  n.CheckNoUnknownKeys();
  return s;
}

Scenario Read(const ConfigNode& root) {
  Scenario s;
  s.source = root.file();
  s.name = root.GetString("name", s.name);
  root.Allow({"description"});  // free text for people
  if (auto d = root.Optional("duration_s")) s.duration_s = d->AsDouble(0.0, 1e6, /*min_exclusive=*/true);
  if (auto d = root.Optional("seed")) s.seed = static_cast<uint64_t>(d->AsInt(0));
  if (auto b = root.Optional("base"))
    s.base = b->AsEnum({"floating", "fixed"}) == "fixed" ? BaseMode::kFixed : BaseMode::kFloating;
  if (auto t = root.Optional("terrain"))
    s.terrain = t->AsEnum({"flat", "blocks"}) == "blocks" ? TerrainKind::kBlocks : TerrainKind::kFlat;
  if (auto b = root.Optional("blocks")) {
    if (s.terrain != TerrainKind::kBlocks)
      b->Fail("block parameters given", "terrain: blocks alongside 'blocks'");
    s.blocks = ReadBlocks(*b);
  }
  // The paper's friction range; a value outside it is almost certainly a typo.
  s.friction = root.GetDouble("friction", s.friction, 0.4, 0.8);
  if (auto p = root.Optional("payload")) s.payload = ReadPayload(*p);
  if (auto p = root.Optional("pushes"))
    for (const ConfigNode& item : p->Items()) s.pushes.push_back(ReadPush(item));
  if (auto c = root.Optional("cart")) s.cart = ReadCart(*c);
  if (auto o = root.Optional("objects")) s.objects = ReadObjects(*o);
  s.objects.capture_distance_m =
      root.GetDouble("grasp_capture_distance_m", s.objects.capture_distance_m, 0.005, 0.3);
  if (auto i = root.Optional("initial")) s.initial = ReadInitial(*i);
  if (s.base == BaseMode::kFixed && s.cart && s.cart->attached) {
    root.Required("base").Fail("base fixed together with an attached cart",
                               "base: floating when a cart is held");
  }
  root.CheckNoUnknownKeys();
  return s;
}

}  // namespace

Scenario LoadScenario(const std::string& path) {
  return Read(ConfigNode::LoadFile(path));
}

Scenario ParseScenario(const std::string& yaml_text, const std::string& source_name) {
  return Read(ConfigNode::LoadString(yaml_text, source_name));
}

const char* ToString(TerrainKind kind) noexcept {
  return kind == TerrainKind::kBlocks ? "blocks" : "flat";
}

}  // namespace locomanip::sim
