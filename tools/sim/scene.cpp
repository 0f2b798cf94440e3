#include "tools/sim/scene.hpp"

#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "locomanip/model/mjcf.hpp"
#include "locomanip/model/ordering.hpp"
#include "tools/sim/objects.hpp"

namespace locomanip::sim {
namespace {

std::string N(double x) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", x == 0.0 ? 0.0 : x);
  return buf;
}
std::string N3(const std::array<double, 3>& v) { return N(v[0]) + " " + N(v[1]) + " " + N(v[2]); }

// q = qz(yaw) · qy(pitch) · qx(roll): the URDF fixed-axis convention R = Rz Ry Rx of the description.
std::array<double, 4> QuatFromRpy(const std::array<double, 3>& rpy) {
  const double cr = std::cos(0.5 * rpy[0]), sr = std::sin(0.5 * rpy[0]);
  const double cp = std::cos(0.5 * rpy[1]), sp = std::sin(0.5 * rpy[1]);
  const double cy = std::cos(0.5 * rpy[2]), sy = std::sin(0.5 * rpy[2]);
  return {cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
          cr * cp * sy - sr * sp * cy};
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

std::unique_ptr<mjModel, ModelDeleter> CompileXml(const std::string& xml) {
  return std::unique_ptr<mjModel, ModelDeleter>(CompileMjcf(xml));
}

// Replaces the trunk's opening tag so that qpos0 (the body's XML pose) is the initial base pose.
std::string WithTrunkPose(const std::string& robot_body, const std::string& trunk, const InitialState& s) {
  const std::string open = "<body name=\"" + trunk + "\"";
  const auto begin = robot_body.find(open);
  const auto end = begin == std::string::npos ? begin : robot_body.find('>', begin);
  if (end == std::string::npos) throw std::runtime_error("scene: trunk body '" + trunk + "' not in the MJCF");
  const std::array<double, 4>& q = s.base_quat;
  return robot_body.substr(0, begin) + open + " pos=\"" + N3(s.base_pos) + "\" quat=\"" + N(q[0]) + " " + N(q[1]) +
         " " + N(q[2]) + " " + N(q[3]) + "\"" + robot_body.substr(end);
}

// Inserts `xml` right after the end-effector <site .../> element: a child of the site's body.
std::string InsertAfterSite(const std::string& robot_body, const std::string& site, const std::string& xml) {
  const auto at = robot_body.find("<site name=\"" + site + "\"");
  const auto end = at == std::string::npos ? at : robot_body.find("/>", at);
  if (end == std::string::npos) throw std::runtime_error("scene: site '" + site + "' not in the MJCF");
  return robot_body.substr(0, end + 2) + "\n" + xml + robot_body.substr(end + 2);
}

const model::SiteDescription& FindSite(const model::RobotDescription& d, const std::string& name, int* body) {
  for (std::size_t b = 0; b < d.bodies.size(); ++b)
    for (const auto& s : d.bodies[b].sites)
      if (s.name == name) {
        *body = static_cast<int>(b);
        return s;
      }
  throw std::runtime_error("scene: the description has no site '" + name + "'");
}

std::string Document(const model::MjcfSections& s, const std::string& robot_body, const std::string& world_extra,
                     const std::string& equality_extra, double friction) {
  std::string out = "<mujoco model=\"locomanip_sim\">\n" + s.header;
  // A checker floor makes motion visible in videos; the friction is the scenario's.
  out += "  <asset>\n"
         "    <texture name=\"grid\" type=\"2d\" builtin=\"checker\" rgb1=\"0.32 0.36 0.42\" rgb2=\"0.22 0.26 0.3\""
         " width=\"512\" height=\"512\"/>\n"
         "    <material name=\"grid\" texture=\"grid\" texrepeat=\"1 1\" texuniform=\"true\" reflectance=\"0\"/>\n"
         "  </asset>\n";
  out += "  <worldbody>\n"
         "    <light name=\"sun\" pos=\"0 0 4\" dir=\"0.3 0.2 -1\" directional=\"true\" castshadow=\"false\"/>\n"
         "    <geom name=\"ground\" type=\"plane\" size=\"0 0 0.05\" material=\"grid\" friction=\"" +
         N(friction) + " 0.02 0.01\"/>\n";
  out += robot_body + world_extra + "  </worldbody>\n";
  const std::string equality = s.equality + equality_extra;
  if (!equality.empty()) out += "  <equality>\n" + equality + "  </equality>\n";
  out += "  <actuator>\n" + s.actuators + "  </actuator>\n  <sensor>\n" + s.sensors + "  </sensor>\n</mujoco>\n";
  return out;
}

// Puts the robot in `s` (base pose, legs, arm) on a probe model and runs the kinematics.
void PoseProbe(const mjModel* m, mjData* d, const InitialState& s) {
  mj_resetData(m, d);
  for (int i = 0; i < 3; ++i) d->qpos[i] = s.base_pos[static_cast<std::size_t>(i)];
  for (int i = 0; i < 4; ++i) d->qpos[3 + i] = s.base_quat[static_cast<std::size_t>(i)];
  for (int i = 0; i < model::kNumLegJoints; ++i) d->qpos[model::kLegQpos[i]] = s.leg_q[static_cast<std::size_t>(i)];
  for (int j = 0; j < model::kNumArmJoints; ++j) d->qpos[model::kArmQpos[j]] = s.arm_q[static_cast<std::size_t>(j)];
  mj_kinematics(m, d);
}

}  // namespace

mjModel* CompileMjcf(const std::string& xml) {
  auto vfs = std::make_unique<mjVFS>();  // large (thousands of file slots): not on the stack
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), "scene.xml", static_cast<int>(xml.size())) != 0)
    throw std::runtime_error("MuJoCo VFS: cannot create scene.xml");
  const int i = mj_findFileVFS(vfs.get(), "scene.xml");
  std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs->filedata[i]));
  char error[1000] = "";
  mjModel* m = mj_loadXML("scene.xml", vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (!m) throw std::runtime_error(std::string("simulator scene does not compile: ") + error);
  return m;
}

Scene BuildScene(const model::RobotDescription& description, const Scenario& scenario, uint64_t seed) {
  model::MjcfOptions options;
  options.fingers = model::FingerMode::kJoints;
  options.ground = false;  // the scene writes its own ground (friction, material)
  const model::MjcfSections sections = model::GenerateMjcfSections(description, options);
  const std::string trunk = description.bodies.at(0).name;

  Scene scene;
  InitialState& init = scene.initial;
  const InitialSpec& spec = scenario.initial;
  if (spec.leg_q) {
    init.leg_q = *spec.leg_q;
  } else if (spec.pose == InitialPose::kLying) {
    // Legs folded under the trunk: the SDK example's crouch target (go2.md §3.5: base 0.128 m over the ground).
    for (int leg = 0; leg < model::kNumLegs; ++leg) {
      init.leg_q[static_cast<std::size_t>(3 * leg + 0)] = 0.0;
      init.leg_q[static_cast<std::size_t>(3 * leg + 1)] = 1.36;
      init.leg_q[static_cast<std::size_t>(3 * leg + 2)] = -2.65;
    }
  } else {
    init.leg_q = description.nominal.leg_q;
  }
  init.arm_q = spec.arm_q ? *spec.arm_q : description.nominal.arm_q;
  init.base_quat = QuatFromRpy(spec.base_rpy_rad);
  init.base_pos = {spec.base_xy_m[0], spec.base_xy_m[1], 0.0};

  // Probe: the robot alone, to place it on the ground and find where the end effector starts.
  {
    const std::string probe_xml = Document(sections, sections.robot_body, "", "", scenario.friction);
    auto m = CompileXml(probe_xml);
    std::unique_ptr<mjData, DataDeleter> d(mj_makeData(m.get()));
    if (spec.base_z_m) {
      init.base_pos[2] = *spec.base_z_m;
    } else {
      PoseProbe(m.get(), d.get(), init);
      double lowest = 1e9;  // lowest point of any foot sphere with the base origin at z = 0
      for (const auto& foot : description.feet) {
        const int site = mj_name2id(m.get(), mjOBJ_SITE, foot.name.c_str());
        if (site < 0) throw std::runtime_error("scene: no foot site '" + foot.name + "'");
        lowest = std::min(lowest, d->site_xpos[3 * site + 2] - foot.radius);
      }
      init.base_pos[2] = -lowest;  // feet just touching: no drop, no initial penetration
    }
    PoseProbe(m.get(), d.get(), init);
    const int ee = mj_name2id(m.get(), mjOBJ_SITE, description.arm.end_effector_site.c_str());
    if (ee < 0) throw std::runtime_error("scene: no end-effector site '" + description.arm.end_effector_site + "'");
    for (int i = 0; i < 3; ++i) init.ee_pos[static_cast<std::size_t>(i)] = d->site_xpos[3 * ee + i];
  }

  std::string robot_body = WithTrunkPose(sections.robot_body, trunk, init);
  int ee_body = -1;
  const model::SiteDescription& ee_site = FindSite(description, description.arm.end_effector_site, &ee_body);

  if (scenario.payload) {
    // A cube at the end effector (plus offset, in the site frame), rigidly part of the hand: collides with the
    // world like every robot geom (contype 1, conaffinity 0), never with the robot.
    const PayloadSpec& p = *scenario.payload;
    const Eigen::Vector3d offset(p.offset_m[0], p.offset_m[1], p.offset_m[2]);
    const Eigen::Vector3d pos = ee_site.pos + ee_site.R * offset;
    const double inertia = p.mass_kg * (2 * p.size_m) * (2 * p.size_m) / 6.0;  // solid cube about its centre
    const std::string xml = "<body name=\"payload\" pos=\"" + N(pos.x()) + " " + N(pos.y()) + " " + N(pos.z()) +
                            "\">\n  <inertial pos=\"0 0 0\" mass=\"" + N(p.mass_kg) + "\" diaginertia=\"" +
                            N(inertia) + " " + N(inertia) + " " + N(inertia) +
                            "\"/>\n  <geom name=\"payload\" type=\"box\" size=\"" + N(p.size_m) + " " + N(p.size_m) +
                            " " + N(p.size_m) + "\" contype=\"1\" conaffinity=\"0\" rgba=\"0.85 0.45 0.1 1\"/>\n</body>";
    robot_body = InsertAfterSite(robot_body, ee_site.name, xml);
  }

  std::string world_extra;
  if (scenario.terrain == TerrainKind::kBlocks) {
    scene.blocks = GenerateBlocks(scenario.blocks, seed);
    world_extra += BlocksToMjcf(scene.blocks, scenario.friction);
  }

  std::string equality_extra;
  if (scenario.base == BaseMode::kFixed) {
    // Welded to the world at qpos0, which is the initial base pose (WithTrunkPose). Stiffer than the default
    // solref so that the hung robot sags less than a millimetre.
    equality_extra += "    <weld name=\"fixed_base\" body1=\"" + trunk + "\" solref=\"0.004 1\"/>\n";
  }
  if (scenario.cart) {
    const CartSpec& c = *scenario.cart;
    const double yaw = spec.base_rpy_rad[2];
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    const std::array<double, 3> centre = {init.base_pos[0] + cy * c.distance_m, init.base_pos[1] + sy * c.distance_m,
                                          c.wheel_radius_m + c.half_size_m[2]};
    // Handle tip = the end effector's start position, in the cart frame (cart yawed like the base).
    const double dx = init.ee_pos[0] - centre[0], dy = init.ee_pos[1] - centre[1], dz = init.ee_pos[2] - centre[2];
    scene.cart_handle_tip = {cy * dx + sy * dy, -sy * dx + cy * dy, dz};
    const double hx = c.half_size_m[0], hy = c.half_size_m[1], hz = c.half_size_m[2], r = c.wheel_radius_m;
    const double mass = c.mass_kg + c.payload_kg;
    const double ix = mass * (hy * hy + hz * hz) / 3.0, iy = mass * (hx * hx + hz * hz) / 3.0,
                 iz = mass * (hx * hx + hy * hy) / 3.0;  // solid box of half sizes h: m (a² + b²) / 3
    std::string cart = "    <body name=\"cart\" pos=\"" + N3(centre) + "\" quat=\"" + N(std::cos(0.5 * yaw)) +
                       " 0 0 " + N(std::sin(0.5 * yaw)) + "\">\n      <freejoint name=\"cart_free\"/>\n" +
                       "      <inertial pos=\"0 0 0\" mass=\"" + N(mass) + "\" diaginertia=\"" + N(ix) + " " +
                       N(iy) + " " + N(iz) + "\"/>\n      <geom name=\"cart_box\" type=\"box\" size=\"" + N(hx) +
                       " " + N(hy) + " " + N(hz) + "\" rgba=\"0.2 0.45 0.7 1\"/>\n";
    if (c.payload_kg > 0)
      cart += "      <geom name=\"cart_load\" type=\"box\" pos=\"0 0 " + N(hz + 0.05) + "\" size=\"" + N(0.6 * hx) +
              " " + N(0.6 * hy) + " 0.05\" rgba=\"0.7 0.6 0.3 1\"/>\n";
    // Wheels: low-friction spheres at the box's bottom corners. Sliding on them is how the "wheels" roll.
    for (int sx = -1; sx <= 1; sx += 2)
      for (int syy = -1; syy <= 1; syy += 2)
        cart += "      <geom name=\"cart_wheel_" + std::to_string((sx + 1) + (syy + 1) / 2) +
                "\" type=\"sphere\" size=\"" + N(r) + "\" pos=\"" + N(sx * (hx - r)) + " " + N(syy * (hy - r)) +
                " " + N(-hz) + "\" friction=\"" + N(c.wheel_friction) +
                " 0.001 0.0001\" priority=\"2\" rgba=\"0.1 0.1 0.1 1\"/>\n";
    // Visual-only handle from the cart's rear top edge to the gripper.
    cart += "      <geom name=\"cart_handle\" type=\"capsule\" size=\"0.012\" fromto=\"" + N(-hx) + " 0 " + N(hz) +
            " " + N3(scene.cart_handle_tip) + "\" contype=\"0\" conaffinity=\"0\" rgba=\"0.6 0.6 0.6 1\"/>\n";
    cart += "    </body>\n";
    world_extra += cart;
    if (c.attached) {
      const std::string ee_body_name = description.bodies.at(static_cast<std::size_t>(ee_body)).name;
      equality_extra += "    <connect name=\"grip\" body1=\"" + ee_body_name + "\" body2=\"cart\" anchor=\"" +
                        N(ee_site.pos.x()) + " " + N(ee_site.pos.y()) + " " + N(ee_site.pos.z()) +
                        "\" solref=\"0.01 1\"/>\n";
    }
  }
  if (!scenario.objects.empty()) {
    const ObjectsXml objects = ObjectsMjcf(scenario.objects,
                                           description.bodies.at(static_cast<std::size_t>(ee_body)).name, ee_site.pos);
    world_extra += objects.worldbody;
    equality_extra += objects.equality;
  }
  scene.xml = Document(sections, robot_body, world_extra, equality_extra, scenario.friction);
  return scene;
}

}  // namespace locomanip::sim
