// Synthetic trot generator (synthetic_gait.hpp).
//
// Trunk: in the yaw frame the speed (v_x, v_y) and the yaw rate follow s(t / ramp_s) (smoothstep); the world
// velocity v = Rz(ψ)(v_x, v_y, 0) + ż e_z is integrated on a grid 8× finer than the samples (trapezoid), so
// the sampled positions are the integral of the sampled velocities to ~1e-9 m. Orientation R = Rz(ψ) Ry(ϑ)
// Rx(φ) with sinusoidal roll and pitch; ω_T = E_B(θ) θ̇ and ω̇_T = E_B θ̈ + Ė_B θ̇ in closed form; a = dv/dt in
// closed form. Feet: per leg a state machine on the trot schedule; stance centres roll by ρ (Δrotvec_calf ×
// e_z) per sample (no-slip rolling of a sphere of radius ρ on flat ground), swing centres follow a quintic
// from lift-off to the touchdown point p(t_mid) + Rz(ψ(t_mid)) n_i (n_i: nominal-stance foot offset, t_mid:
// next mid-stance) plus a 64 s³(1 − s)³ height bump. Each stance also slides its foot by a random horizontal
// vector (slip, smoothstep over the stance), and the encoders carry constant calibration offsets.
#include "wbc/estimator/testing/synthetic_gait.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "locomanip/model/algorithms.hpp"
#include "locomanip/model/description.hpp"
#include "locomanip/model/floating_arm.hpp"
#include "locomanip/model/ordering.hpp"

namespace locomanip::wbc::testing {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;
constexpr int kFine = 8;  // integration grid points per sample

struct Ramp {  // s(t/T) = 3u² − 2u³, its derivative and integral
  double T;
  double Value(double t) const {
    if (T <= 0) return 1.0;
    const double u = std::clamp(t / T, 0.0, 1.0);
    return u * u * (3 - 2 * u);
  }
  double Rate(double t) const {
    if (T <= 0 || t >= T || t <= 0) return 0.0;
    const double u = t / T;
    return 6 * u * (1 - u) / T;
  }
  double Integral(double t) const {
    if (T <= 0) return t;
    if (t >= T) return T / 2 + (t - T);
    const double u = std::max(0.0, t) / T;
    return T * (u * u * u - u * u * u * u / 2);
  }
};

struct BaseKinematics {
  Vector3d theta, theta_dot, theta_ddot;  // roll, pitch, yaw and rates
  Vector3d v, a;                          // world
  Matrix3d R;
  Vector3d w_T, wdot_T;
};

BaseKinematics EvaluateBase(const GaitConfig& c, double t) {
  const Ramp ramp{c.ramp_s};
  const double f = 1.0 / c.gait_period;
  const double om = 2 * kPi * f;
  BaseKinematics b;
  const double s = ramp.Value(t), sd = ramp.Rate(t);
  b.theta = Vector3d(c.roll_amplitude * std::sin(om * t), c.pitch_amplitude * std::cos(om * t),
                     c.yaw_rate * ramp.Integral(t));
  b.theta_dot = Vector3d(c.roll_amplitude * om * std::cos(om * t), -c.pitch_amplitude * om * std::sin(om * t),
                         c.yaw_rate * s);
  b.theta_ddot = Vector3d(-c.roll_amplitude * om * om * std::sin(om * t),
                          -c.pitch_amplitude * om * om * std::cos(om * t), c.yaw_rate * sd);
  const double psi = b.theta(2), psid = b.theta_dot(2);
  const double cy = std::cos(psi), sy = std::sin(psi);
  const double vx = c.forward_speed * s, vy = c.lateral_speed * s;
  const double ax = c.forward_speed * sd, ay = c.lateral_speed * sd;
  const double oz = 2 * om;  // bob at twice the gait frequency
  b.v = Vector3d(cy * vx - sy * vy, sy * vx + cy * vy, c.height_amplitude * oz * std::cos(oz * t));
  b.a =
      Vector3d(cy * ax - sy * ay - psid * (sy * vx + cy * vy), sy * ax + cy * ay + psid * (cy * vx - sy * vy),
               -c.height_amplitude * oz * oz * std::sin(oz * t));
  // On a slope z_ground = h0 + slope·x the trunk keeps its height above the local ground.
  b.v.z() += c.ground_slope * b.v.x();
  b.a.z() += c.ground_slope * b.a.x();
  b.R = model::RotationZYX<double>(b.theta);
  const Matrix3d E = model::EulerRatesToBodyAngularVelocity<double>(b.theta);
  b.w_T = E * b.theta_dot;
  b.wdot_T = E * b.theta_ddot + model::EulerBodyRateDerivativeTimesRate<double>(b.theta, b.theta_dot);
  return b;
}

double Quintic(double s) {
  return s * s * s * (10 - 15 * s + 6 * s * s);
}

// Leg IK on the model: the four foot centres (trunk frame) → the 12 leg angles, Newton from `q_legs`.
class LegIk {
 public:
  explicit LegIk(const model::Model<double, 16>& robot) : model_(robot), data_(robot) {
    for (int leg = 0; leg < 4; ++leg) {
      frame_[leg] = model_.FrameId(std::string(model::kLegNames[leg]) + "_foot");
      calf_[leg] = model_.frames[frame_[leg]].link;
    }
    q_.setZero();
    q_(3) = 1;
  }
  // Solves in place; returns the world orientation of each calf given R_WT.
  void Solve(const std::array<Vector3d, 4>& r_T, std::array<double, 12>& q_legs) {
    for (int i = 0; i < 12; ++i) q_(7 + i) = q_legs[i];
    for (int it = 0;; ++it) {
      model::ForwardKinematics(model_, data_, q_);
      double err_max = 0;
      for (int leg = 0; leg < 4; ++leg) {
        const Vector3d err = r_T[leg] - model::FramePosition(model_, data_, frame_[leg]);
        err_max = std::max(err_max, err.cwiseAbs().maxCoeff());
        model::FramePointJacobian(model_, data_, frame_[leg], J_);
        const Matrix3d Jl = J_.block<3, 3>(0, 6 + 3 * leg);
        q_.segment<3>(7 + 3 * leg) += Jl.partialPivLu().solve(err);
      }
      if (err_max < 1e-12) break;
      if (it > 40) throw std::runtime_error("synthetic gait: leg IK did not converge (unreachable foot)");
    }
    model::ForwardKinematics(model_, data_, q_);
    for (int i = 0; i < 12; ++i) q_legs[i] = q_(7 + i);
  }
  Matrix3d CalfRotation_T(int leg) const { return data_.R_WL[calf_[leg]]; }
  Vector3d Foot_T(int leg) const { return model::FramePosition(model_, data_, frame_[leg]); }

 private:
  model::Model<double, 16> model_;
  model::Data<double, 16> data_;
  Eigen::Matrix<double, 23, 1> q_;
  Eigen::Matrix<double, 3, 22> J_;
  std::array<int, 4> frame_{}, calf_{};
};

// The trunk position and yaw on a grid kFine times finer than the samples (trapezoid on the velocity), long
// enough for the touchdown targets beyond the last sample.
struct TrunkPath {
  double h = 0;  // grid step
  int n_fine = 0;
  std::vector<Vector3d> p;
  std::vector<double> psi;

  // The grid point nearest t (clamped to the grid).
  std::pair<Vector3d, double> At(double t) const {
    const int j = std::clamp(static_cast<int>(std::llround(t / h)), 0, n_fine);
    return std::make_pair(p[j], psi[j]);
  }
};

TrunkPath IntegrateTrunk(const GaitConfig& c, int n) {
  const double T = c.gait_period;
  TrunkPath tp;
  tp.h = c.dt / kFine;
  const double h = tp.h;
  tp.n_fine = (n + static_cast<int>(2 * T / c.dt) + 2) * kFine;
  const int n_fine = tp.n_fine;
  tp.p.resize(n_fine + 1);
  tp.psi.resize(n_fine + 1);
  tp.p[0] = Vector3d(0, 0, c.ground_height + c.body_height + c.height_amplitude * std::sin(0.0));
  BaseKinematics prev = EvaluateBase(c, 0);
  tp.psi[0] = prev.theta(2);
  for (int j = 1; j <= n_fine; ++j) {
    const BaseKinematics b = EvaluateBase(c, j * h);
    tp.p[j] = tp.p[j - 1] + 0.5 * h * (prev.v + b.v);
    tp.psi[j] = b.theta(2);
    prev = b;
  }
  return tp;
}

// The menagerie home pose (0, 0.9, −1.8) of every leg: the nominal stance, and the leg IK's first guess.
std::array<double, 12> HomeLegs() {
  std::array<double, 12> q_legs{};
  for (int leg = 0; leg < 4; ++leg) {
    q_legs[3 * leg + 0] = 0.0;
    q_legs[3 * leg + 1] = 0.9;
    q_legs[3 * leg + 2] = -1.8;
  }
  return q_legs;
}

// Nominal stance offsets n_i: the feet at the joint angles q_legs, trunk frame.
std::array<Vector3d, 4> NominalFeet(const model::Model<double, 16>& robot,
                                    const std::array<double, 12>& q_legs) {
  std::array<Vector3d, 4> nominal;
  Eigen::Matrix<double, 23, 1> q = Eigen::Matrix<double, 23, 1>::Zero();
  q(3) = 1;
  for (int i = 0; i < 12; ++i) q(7 + i) = q_legs[i];
  model::Data<double, 16> d(robot);
  model::ForwardKinematics(robot, d, q);
  for (int leg = 0; leg < 4; ++leg) {
    nominal[leg] =
        model::FramePosition(robot, d, robot.FrameId(std::string(model::kLegNames[leg]) + "_foot"));
  }
  return nominal;
}

// What the schedule of one run needs: the trunk's path, the nominal stance and the trot phase offsets.
struct Schedule {
  const GaitConfig& c;
  bool standing;
  TrunkPath trunk;
  std::array<Vector3d, 4> nominal;
  std::array<double, 4> offset = {0.0, 0.5, 0.5, 0.0};  // FR, FL, RR, RL: trot

  // The touchdown point of `leg` for its next mid-stance t_mid: p(t_mid) + Rz(ψ(t_mid)) n_i, on the ground.
  Vector3d Foothold(int leg, double t_mid) const {
    const auto [p, psi] = trunk.At(t_mid);
    const Vector3d n_xy(nominal[leg].x(), nominal[leg].y(), 0.0);
    Vector3d f = p + Eigen::AngleAxisd(psi, Vector3d::UnitZ()).toRotationMatrix() * n_xy;
    f.z() = c.ground_height + c.ground_slope * f.x() + c.foot_radius;
    return f;
  }
};

struct LegState {
  bool stance = true;
  Vector3d centre, prev_centre, lift_off, touchdown;
  double t_lo = 0, t_td = 0;
  Matrix3d R_calf_W = Matrix3d::Identity();
  bool have_calf = false;
  Vector3d slip = Vector3d::Zero();  // this stance's total slide
  double slip_done = 0;              // smoothstep fraction of it already applied
};

// The random slide of each stance (GaitConfig::slip_sigma), its own stream so the sensors' draws do not
// depend on it.
struct SlipSource {
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
};

// The schedule at t: contact flags and stance phases into s.contact; a touchdown ends the swing on its target
// and draws the stance's slip, a lift-off plans the swing from the schedule's exact times; swing feet follow
// their curve. rolling: the stance feet whose centre rolls this sample.
void AdvanceSchedule(const Schedule& sch, double t, SlipSource& slip, std::array<LegState, 4>& legs,
                     GaitSample& s, std::array<bool, 4>& rolling) {
  const GaitConfig& c = sch.c;
  const double T = c.gait_period;
  const bool standing = sch.standing;
  for (int leg = 0; leg < 4; ++leg) {
    LegState& L = legs[leg];
    double phi = standing ? 0.5 : std::fmod(t / T + sch.offset[leg], 1.0);
    const bool stance = standing || phi < c.duty;
    s.contact.stance[leg] = stance;
    s.contact.stance_phase[leg] = standing ? 0.5 : (stance ? phi / c.duty : 0.0);
    if (stance && !L.stance) {  // touchdown: the swing ended on its target
      L.centre = L.touchdown;
      L.have_calf = false;
      L.slip = Vector3d(c.slip_sigma * slip.normal(slip.rng), c.slip_sigma * slip.normal(slip.rng), 0.0);
      L.slip_done = 0;
    } else if (!stance && L.stance) {  // lift-off: plan the swing from the schedule's exact times
      L.lift_off = L.centre;
      L.t_lo = t - (phi - c.duty) * T;
      L.t_td = L.t_lo + (1 - c.duty) * T;
      L.touchdown = sch.Foothold(leg, L.t_td + c.duty * T / 2);
    }
    L.stance = stance;
    if (!stance) {
      const double u = std::clamp((t - L.t_lo) / (L.t_td - L.t_lo), 0.0, 1.0);
      L.centre = L.lift_off + (L.touchdown - L.lift_off) * Quintic(u);
      L.centre.z() += c.swing_height * 64 * u * u * u * (1 - u) * (1 - u) * (1 - u);
    }
    rolling[leg] = stance && c.rolling_feet && c.foot_radius > 0 && L.have_calf;
  }
}

// The leg angles (q_legs, solved in place) and the foot centres of sample s. Stance feet slide by their slip;
// a rolling stance foot's displacement depends on its calf's rotation over the step, which depends on where
// the foot is: iterate the fixed point c_k = c_k−1 + rotvec(R_calf,k R_calf,k−1ᵀ) × ρ e_z to 1e-13 m (it
// contracts by ~ρ / leg length per iteration).
void SolveFeet(const GaitConfig& c, bool standing, const BaseKinematics& b,
               const std::array<bool, 4>& rolling, LegIk& ik, std::array<LegState, 4>& legs,
               std::array<double, 12>& q_legs, GaitSample& s) {
  auto solve = [&]() {
    std::array<Vector3d, 4> r_T;
    for (int leg = 0; leg < 4; ++leg) r_T[leg] = b.R.transpose() * (legs[leg].centre - s.p_WT_W);
    ik.Solve(r_T, q_legs);
  };
  std::array<Vector3d, 4> start;
  for (int leg = 0; leg < 4; ++leg) {
    LegState& L = legs[leg];
    if (s.contact.stance[leg] && !standing) {
      const double u = s.contact.stance_phase[leg], sm = u * u * (3 - 2 * u);
      L.centre += (sm - L.slip_done) * L.slip;
      L.slip_done = sm;
    }
    start[leg] = L.centre;
  }
  solve();
  for (int it = 0; it < 20; ++it) {
    double change = 0;
    for (int leg = 0; leg < 4; ++leg) {
      if (!rolling[leg]) continue;
      const Matrix3d R_calf = b.R * ik.CalfRotation_T(leg);
      const Eigen::AngleAxisd d(R_calf * legs[leg].R_calf_W.transpose());
      const Vector3d next = start[leg] + (d.angle() * d.axis()).cross(Vector3d(0, 0, c.foot_radius));
      change = std::max(change, (next - legs[leg].centre).norm());
      legs[leg].centre = next;
    }
    if (change < 1e-13) break;
    solve();
  }
  for (int leg = 0; leg < 4; ++leg) {
    legs[leg].R_calf_W = b.R * ik.CalfRotation_T(leg);
    legs[leg].have_calf = true;
    s.p_WFoot_W[leg] = legs[leg].centre;
  }
}

// The sensors' random errors: white noise per sample, and the constant biases and encoder offsets drawn
// first, all from one stream seeded with GaitConfig::seed.
struct SensorErrors {
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
  Vector3d acc_bias, att_bias;
  std::array<double, 12> offset_q{};

  explicit SensorErrors(const GaitConfig& c) : rng(c.seed) {
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    acc_bias =
        Vector3d(c.accel_bias * uniform(rng), c.accel_bias * uniform(rng), c.accel_bias * uniform(rng));
    att_bias = Vector3d(c.attitude_bias * uniform(rng), c.attitude_bias * uniform(rng), 0.0);
    for (double& o : offset_q) o = c.joint_offset * uniform(rng);
  }
};

// The IMU of sample s: attitude (with its bias and noise) as quaternion and roll-pitch-yaw, gyro, and the
// specific force at the IMU's position in the trunk.
void FillImu(const GaitConfig& c, const BaseKinematics& b, const Vector3d& g, SensorErrors& e,
             ipc::Go2State& st) {
  std::mt19937_64& rng = e.rng;
  std::normal_distribution<double>& normal = e.normal;
  const Vector3d dtheta(e.att_bias.x() + c.attitude_noise * normal(rng),
                        e.att_bias.y() + c.attitude_noise * normal(rng), c.attitude_noise * normal(rng));
  const Matrix3d R_meas =
      b.R * (dtheta.norm() > 0 ? Eigen::AngleAxisd(dtheta.norm(), dtheta.normalized()).toRotationMatrix()
                               : Matrix3d::Identity());
  const Eigen::Quaterniond quat(R_meas);
  st.imu_quat[0] = static_cast<float>(quat.w());
  st.imu_quat[1] = static_cast<float>(quat.x());
  st.imu_quat[2] = static_cast<float>(quat.y());
  st.imu_quat[3] = static_cast<float>(quat.z());
  const Vector3d rpy = model::EulerZYX<double>(R_meas);
  const Vector3d r_W = b.R * c.p_TImu_T, w_W = b.R * b.w_T, wdot_W = b.R * b.wdot_T;
  const Vector3d a_imu = b.a + wdot_W.cross(r_W) + w_W.cross(w_W.cross(r_W));
  const Vector3d f_T = b.R.transpose() * (a_imu - g) + e.acc_bias;
  for (int i = 0; i < 3; ++i) {
    st.imu_rpy[i] = static_cast<float>(rpy(i));
    st.imu_gyro[i] = static_cast<float>(b.w_T(i) + c.gyro_noise * normal(rng));
    st.imu_acc[i] = static_cast<float>(f_T(i) + c.accel_noise * normal(rng));
  }
}

// The encoders of sample k: true angles plus offset and noise; velocities by central differences (one-sided
// at the ends) plus noise.
void FillJoints(const GaitConfig& c, const std::vector<std::array<double, 12>>& q_true, int k,
                SensorErrors& e, ipc::Go2State& st) {
  const int n = static_cast<int>(q_true.size());
  const int km = std::max(0, k - 1), kp = std::min(n - 1, k + 1);
  for (int i = 0; i < 12; ++i) {
    const double dq = (q_true[kp][i] - q_true[km][i]) / ((kp - km) * c.dt);
    st.q[i] = static_cast<float>(q_true[k][i] + e.offset_q[i] + c.joint_position_noise * e.normal(e.rng));
    st.dq[i] = static_cast<float>(dq + c.joint_velocity_noise * e.normal(e.rng));
  }
}

// What the estimator reads for every sample (GaitSample::state), from the truth already in `out`.
void SynthesizeSensors(const model::Model<double, 16>& robot, const GaitConfig& c,
                       const std::vector<std::array<double, 12>>& q_true, std::vector<GaitSample>& out) {
  SensorErrors e(c);
  const Vector3d g(robot.gravity_W);
  const int n = static_cast<int>(out.size());
  for (int k = 0; k < n; ++k) {
    GaitSample& s = out[k];
    const BaseKinematics b = EvaluateBase(c, s.t);
    ipc::Go2State& st = s.state;
    st = ipc::Go2State{};
    st.header.stamp_ns = static_cast<int64_t>(std::llround(s.t * 1e9));
    st.header.seq = static_cast<uint64_t>(k + 1);
    st.tick = static_cast<uint32_t>(std::llround(s.t * 1e3));
    st.motor_mode_bits = 0xfff;
    FillImu(c, b, g, e, st);
    FillJoints(c, q_true, k, e, st);
  }
}

}  // namespace

const model::Model<double, 16>& ShippedRobot() {
  static const model::Model<double, 16> robot =
      model::BuildRobotModel(model::LoadRobotDescription(model::DefaultRobotDescriptionPath()));
  return robot;
}

// The truth sample by sample (trunk from the closed forms and the integrated path, feet from the schedule and
// the leg IK), then the sensors.
std::vector<GaitSample> GenerateGait(const model::Model<double, 16>& robot, const GaitConfig& c) {
  const int n = static_cast<int>(std::llround(c.duration_s / c.dt)) + 1;
  std::array<double, 12> q_legs = HomeLegs();
  const Schedule sch{c, c.duty >= 1.0, IntegrateTrunk(c, n), NominalFeet(robot, q_legs)};
  LegIk ik(robot);
  SlipSource slip{std::mt19937_64(c.seed ^ 0x5bd1e995u)};
  std::array<LegState, 4> legs;
  for (int leg = 0; leg < 4; ++leg) {
    legs[leg].centre = sch.Foothold(leg, 0.0);
    legs[leg].prev_centre = legs[leg].centre;
  }

  std::vector<GaitSample> out(n);
  std::vector<std::array<double, 12>> q_true(n);
  for (int k = 0; k < n; ++k) {
    const double t = k * c.dt;
    const BaseKinematics b = EvaluateBase(c, t);
    GaitSample& s = out[k];
    s.t = t;
    s.p_WT_W = sch.trunk.p[k * kFine];
    s.v_WT_W = b.v;
    s.R_WT = b.R;
    s.w_WT_T = b.w_T;
    std::array<bool, 4> rolling{};
    AdvanceSchedule(sch, t, slip, legs, s, rolling);
    SolveFeet(c, sch.standing, b, rolling, ik, legs, q_legs, s);
    q_true[k] = q_legs;
    s.q = q_legs;
  }
  SynthesizeSensors(robot, c, q_true, out);
  return out;
}

}  // namespace locomanip::wbc::testing
