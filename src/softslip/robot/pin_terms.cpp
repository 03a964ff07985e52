// softslip's native Pinocchio pass: the same Pinocchio algorithms, in the same order, as the
// Python path of softslip.robot.finger.Finger.compute, called from numba-compiled code without
// a trip through Python (softslip/robot/native.py builds, caches and loads this file).
//
// Only Pinocchio's headers are used (its algorithms are templates); nothing links against
// libpinocchio, so no ABI has to match. The model is rebuilt here from the Python model's
// numbers (joint kinds and axes, placements, inertias, armature, the tip frame, gravity), so
// every term is Pinocchio's: CRBA, RNEA (nonLinearEffects), the frame Jacobian, the classical
// frame acceleration and velocity. tests/robot/test_native.py checks that the outputs equal
// the Python API's to round-off (this compilation may order a vectorised sum differently from
// Pinocchio's wheel: 1 ulp seen on a perturbed finger, none on the built-in fingers).
#include <cstdint>
#include <new>
#if __has_include(<pinocchio/multibody.hpp>)
#include <pinocchio/multibody.hpp>  // Pinocchio 4
#else
#include <pinocchio/multibody/model.hpp>  // Pinocchio 3
#include <pinocchio/multibody/data.hpp>
#endif

#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>

namespace pin = pinocchio;

namespace softslip_native {
// the joint kinds a softslip finger may have (softslip.robot.loader: 1-DOF revolute or
// prismatic); a smaller variant than Pinocchio's default collection keeps the compile short
template<typename _Scalar, int _Options>
struct JointCollectionTpl {
  typedef _Scalar Scalar;
  static constexpr int Options = _Options;
  typedef pin::JointModelRevoluteTpl<Scalar, Options, 0> JointModelRX;
  typedef pin::JointModelRevoluteTpl<Scalar, Options, 1> JointModelRY;
  typedef pin::JointModelRevoluteTpl<Scalar, Options, 2> JointModelRZ;
  typedef pin::JointModelRevoluteUnalignedTpl<Scalar, Options> JointModelRevoluteUnaligned;
  typedef pin::JointModelPrismaticTpl<Scalar, Options, 0> JointModelPX;
  typedef pin::JointModelPrismaticTpl<Scalar, Options, 1> JointModelPY;
  typedef pin::JointModelPrismaticTpl<Scalar, Options, 2> JointModelPZ;
  typedef pin::JointModelPrismaticUnalignedTpl<Scalar, Options> JointModelPrismaticUnaligned;
  // Pinocchio's Model code asks the variant for a mimic joint, so the type must be in it
  typedef pin::JointModelMimicTpl<Scalar, Options, softslip_native::JointCollectionTpl> JointModelMimic;
  typedef boost::variant<JointModelRX, JointModelRY, JointModelRZ, JointModelRevoluteUnaligned,
                         JointModelPX, JointModelPY, JointModelPZ, JointModelPrismaticUnaligned,
                         boost::recursive_wrapper<JointModelMimic>>
      JointModelVariant;
  typedef pin::JointDataRevoluteTpl<Scalar, Options, 0> JointDataRX;
  typedef pin::JointDataRevoluteTpl<Scalar, Options, 1> JointDataRY;
  typedef pin::JointDataRevoluteTpl<Scalar, Options, 2> JointDataRZ;
  typedef pin::JointDataRevoluteUnalignedTpl<Scalar, Options> JointDataRevoluteUnaligned;
  typedef pin::JointDataPrismaticTpl<Scalar, Options, 0> JointDataPX;
  typedef pin::JointDataPrismaticTpl<Scalar, Options, 1> JointDataPY;
  typedef pin::JointDataPrismaticTpl<Scalar, Options, 2> JointDataPZ;
  typedef pin::JointDataPrismaticUnalignedTpl<Scalar, Options> JointDataPrismaticUnaligned;
  typedef pin::JointDataMimicTpl<Scalar, Options, softslip_native::JointCollectionTpl> JointDataMimic;
  typedef boost::variant<JointDataRX, JointDataRY, JointDataRZ, JointDataRevoluteUnaligned,
                         JointDataPX, JointDataPY, JointDataPZ, JointDataPrismaticUnaligned,
                         boost::recursive_wrapper<JointDataMimic>>
      JointDataVariant;
};
typedef pin::ModelTpl<double, 0, JointCollectionTpl> Model;
typedef pin::DataTpl<double, 0, JointCollectionTpl> Data;
typedef Model::SE3 SE3;
typedef Model::Inertia Inertia;
typedef Model::Frame Frame;
typedef Model::Motion Motion;
}
namespace sn = softslip_native;

struct Plant {
  sn::Model model;
  sn::Data* data;
  pin::FrameIndex fid;
  Eigen::VectorXd zero_a;
  sn::Data::Matrix6x J6;
};

extern "C" {

// types: 0 RX, 1 RY, 2 RZ, 3 revolute unaligned, 4 PX, 5 PY, 6 PZ, 7 prismatic unaligned
void* ss_plant_new(int64_t nj, const int64_t* types, const int64_t* parents, const double* place,
                   const double* axes, const double* inert, int64_t tip_parent,
                   const double* tip_place, const double* gravity, const double* armature) {
  Plant* p = new (std::nothrow) Plant();
  if (!p) return nullptr;
  sn::Model& m = p->model;
  for (int64_t j = 0; j < nj; ++j) {
    Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(place + 12 * j);
    Eigen::Map<const Eigen::Vector3d> t(place + 12 * j + 9);
    sn::SE3 M{Eigen::Matrix3d(R), Eigen::Vector3d(t)};
    Eigen::Vector3d ax(axes[3 * j], axes[3 * j + 1], axes[3 * j + 2]);
    pin::JointIndex par = (pin::JointIndex)parents[j];
    std::string name = "j" + std::to_string(j + 1);
    pin::JointIndex id;
    switch (types[j]) {
      case 0: id = m.addJoint(par, pin::JointModelRX(), M, name); break;
      case 1: id = m.addJoint(par, pin::JointModelRY(), M, name); break;
      case 2: id = m.addJoint(par, pin::JointModelRZ(), M, name); break;
      case 3: id = m.addJoint(par, pin::JointModelRevoluteUnaligned(ax), M, name); break;
      case 4: id = m.addJoint(par, pin::JointModelPX(), M, name); break;
      case 5: id = m.addJoint(par, pin::JointModelPY(), M, name); break;
      case 6: id = m.addJoint(par, pin::JointModelPZ(), M, name); break;
      case 7: id = m.addJoint(par, pin::JointModelPrismaticUnaligned(ax), M, name); break;
      default: delete p; return nullptr;
    }
    const double* I = inert + 13 * j;
    Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Ic(I + 4);
    m.inertias[id] = sn::Inertia(I[0], Eigen::Vector3d(I[1], I[2], I[3]),
                                  sn::Inertia::Symmetric3(Eigen::Matrix3d(Ic)));
  }
  Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Rt(tip_place);
  Eigen::Map<const Eigen::Vector3d> tt(tip_place + 9);
  p->fid = m.addFrame(sn::Frame("tip", (pin::JointIndex)tip_parent,
                                 sn::SE3(Eigen::Matrix3d(Rt), Eigen::Vector3d(tt)), pin::OP_FRAME));
  for (int k = 0; k < m.nv; ++k) m.armature[k] = armature[k];
  m.gravity.linear(Eigen::Vector3d(gravity[0], gravity[1], gravity[2]));
  m.gravity.angular().setZero();
  p->data = new sn::Data(m);
  p->zero_a = Eigen::VectorXd::Zero(m.nv);
  p->J6 = sn::Data::Matrix6x::Zero(6, m.nv);
  return p;
}

void ss_plant_free(void* h) {
  Plant* p = static_cast<Plant*>(h);
  if (p) { delete p->data; delete p; }
}

int64_t ss_plant_nv(void* h) { return static_cast<Plant*>(h)->model.nv; }

// the same calls, in the same order, as softslip.robot.finger.Finger.compute's Python path;
// outputs row-major: Mr (n, n), nle (n), J6 (6, n), acc (6), w (3), p_tip (3)
void ss_plant_terms(int64_t h, int64_t q_, int64_t v_, int64_t Mr_, int64_t nle_, int64_t J6_,
                    int64_t acc_, int64_t w_, int64_t p_) {
  Plant* p = reinterpret_cast<Plant*>(h);
  const sn::Model& m = p->model;
  sn::Data& d = *p->data;
  const int n = m.nv;
  Eigen::Map<const Eigen::VectorXd> q(reinterpret_cast<const double*>(q_), n);
  Eigen::Map<const Eigen::VectorXd> v(reinterpret_cast<const double*>(v_), n);
  pin::forwardKinematics(m, d, q, v, p->zero_a);
  pin::computeJointJacobians(m, d);
  const sn::SE3& oMf = pin::updateFramePlacement(m, d, p->fid);
  p->J6.setZero();
  pin::getFrameJacobian(m, d, p->fid, pin::LOCAL_WORLD_ALIGNED, p->J6);
  sn::Motion a = pin::getFrameClassicalAcceleration(m, d, p->fid, pin::LOCAL_WORLD_ALIGNED);
  sn::Motion vel = pin::getFrameVelocity(m, d, p->fid, pin::LOCAL_WORLD_ALIGNED);
  double* out_p = reinterpret_cast<double*>(p_);
  double* out_w = reinterpret_cast<double*>(w_);
  double* out_a = reinterpret_cast<double*>(acc_);
  for (int k = 0; k < 3; ++k) {
    out_p[k] = oMf.translation()[k];
    out_w[k] = vel.angular()[k];
    out_a[k] = a.linear()[k];
    out_a[3 + k] = a.angular()[k];
  }
  double* J6 = reinterpret_cast<double*>(J6_);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < n; ++c) J6[r * n + c] = p->J6(r, c);
  d.M.fill(0);
  pin::crba(m, d, q, pin::Convention::LOCAL);
  d.M.triangularView<Eigen::StrictlyLower>() = d.M.transpose().triangularView<Eigen::StrictlyLower>();
  double* Mr = reinterpret_cast<double*>(Mr_);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) Mr[r * n + c] = d.M(r, c);
  const Eigen::VectorXd& nle = pin::nonLinearEffects(m, d, q, v);
  double* o = reinterpret_cast<double*>(nle_);
  for (int k = 0; k < n; ++k) o[k] = nle[k];
}
}
