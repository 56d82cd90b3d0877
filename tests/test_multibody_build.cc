// DH tables (validation, both conventions against the textbook products, Corke's PUMA 560 and
// Panda check values, the paper's 3R arm against its closed forms) and the generated chain.

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "multibody_support.h"
#include "robots/multibody_build.h"
#include "test_support.h"
// The definitions of multibody_support.h, compiled here once for every multibody test (see
// multibody_support.h for why they are not a test file or a header of their own).
#include "multibody_support.cc"

namespace geo::multibody {
namespace {

using testing::frame_id;
using testing::report;
using testing::rounds_to;
using tests::max_abs_diff;

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// --- dh_table_error ------------------------------------------------------------------------------

TEST(DhTableError, AcceptsThePumaWhoseLink1HasNoMassButAnInertia) {
  const DhTable puma = testing::puma560_table();
  ASSERT_EQ(puma.links[0].mass, 0.0);
  EXPECT_EQ(dh_table_error(puma), "");
  EXPECT_EQ(dh_table_error(testing::panda_table()), "");
}

TEST(DhTableError, NamesTheOffendingField) {
  const auto error_of = [](const auto& corrupt) {
    DhTable table = testing::puma560_table();
    corrupt(table);
    return dh_table_error(table);
  };
  const auto starts_with = [](const std::string& text, const std::string& prefix) {
    return text.starts_with(prefix);
  };
  std::string e = error_of([](DhTable& t) { t.links[1].mass = -1.0; });
  EXPECT_TRUE(starts_with(e, "links[1].mass: negative")) << e;
  e = error_of([](DhTable& t) { t.links[2].inertia(0, 1) = 0.01; });
  EXPECT_TRUE(starts_with(e, "links[2].inertia: not symmetric")) << e;
  e = error_of([](DhTable& t) { t.links[2].inertia(0, 0) = -0.01; });
  EXPECT_TRUE(starts_with(e, "links[2].inertia: not positive semi-definite")) << e;
  // Symmetric, positive diagonal, but an off-diagonal term makes it indefinite.
  e = error_of([](DhTable& t) { t.links[3].inertia(0, 1) = t.links[3].inertia(1, 0) = 0.01; });
  EXPECT_TRUE(starts_with(e, "links[3].inertia: not positive semi-definite")) << e;
  // A relative asymmetry of 1e-12 is rounding, and accepted.
  e = error_of([](DhTable& t) { t.links[1].inertia(0, 2) = 1e-12 * 0.539; });
  EXPECT_EQ(e, "");
  e = error_of([](DhTable& t) { t.links[0].d = kNaN; });
  EXPECT_TRUE(starts_with(e, "links[0].d: not finite")) << e;
  e = error_of([](DhTable& t) { t.links[4].com.x() = kInf; });
  EXPECT_TRUE(starts_with(e, "links[4].com: not finite")) << e;
  e = error_of([](DhTable& t) { std::swap(t.links[5].lower, t.links[5].upper); });
  EXPECT_TRUE(starts_with(e, "links[5].lower: above upper")) << e;
  e = error_of([](DhTable& t) { t.links[5].upper = kNaN; });
  EXPECT_TRUE(starts_with(e, "links[5].upper")) << e;
  e = error_of([](DhTable& t) { t.links[0].velocity_limit = -1.0; });
  EXPECT_TRUE(starts_with(e, "links[0].velocity_limit")) << e;
  e = error_of([](DhTable& t) { t.links[0].motor_inertia = -1.0; });
  EXPECT_TRUE(starts_with(e, "links[0].motor_inertia: negative")) << e;
  e = error_of([](DhTable& t) { t.links[3].name = "joint2"; });
  EXPECT_TRUE(starts_with(e, "links[3].name: duplicate \"joint2\"")) << e;
  e = error_of([](DhTable& t) { t.links[0].name = "tool"; });
  EXPECT_TRUE(starts_with(e, "links[0].name")) << e;
  e = error_of([](DhTable& t) { t.base.rotation()(0, 0) = 2.0; });
  EXPECT_TRUE(starts_with(e, "base: rotation not orthonormal")) << e;
  e = error_of([](DhTable& t) { t.tool.rotation() = -Eigen::Matrix3d::Identity(); });
  EXPECT_TRUE(starts_with(e, "tool: rotation not orthonormal")) << e;
  e = error_of([](DhTable& t) { t.links.clear(); });
  EXPECT_TRUE(starts_with(e, "links: empty")) << e;

  DhTable table = testing::puma560_table();
  table.links[1].mass = -1.0;
  EXPECT_THROW(build_dh_model(table), std::invalid_argument);
}

// --- build_dh_model: conventions ---------------------------------------------------------------

/// A table exercising every field: revolute and prismatic rows, offsets, fixed angles of the
/// prismatic rows, base and tool.
DhTable mixed_table(DhConvention convention, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  DhTable table;
  table.convention = convention;
  for (int i = 0; i < 6; ++i) {
    DhLink link;
    link.type = (i == 2 || i == 4) ? DhLink::Type::kPrismatic : DhLink::Type::kRevolute;
    link.d = u(rng);
    link.a = u(rng);
    link.alpha = kPi * u(rng);
    link.theta = kPi * u(rng);
    link.offset = u(rng);
    table.links.push_back(link);
  }
  table.base = pinocchio::SE3::Random();
  table.tool = pinocchio::SE3::Random();
  return table;
}

void expect_textbook_kinematics(DhConvention convention) {
  std::mt19937 rng(7);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const DhTable table = mixed_table(convention, rng);
    const pinocchio::Model model = build_dh_model(table);
    ASSERT_EQ(model.nq, 6);
    ASSERT_EQ(model.nv, 6);
    const Eigen::VectorXd q = testing::random_configuration(model, rng);
    const std::vector<Eigen::Matrix4d> expected = testing::dh_frame_poses(table, q);
    for (std::size_t i = 0; i <= table.links.size(); ++i) {
      const pinocchio::SE3 oMi =
          testing::frame_pose(model, q, frame_id(model, "link" + std::to_string(i)));
      worst = std::max(worst, max_abs_diff(oMi.toHomogeneousMatrix(), expected[i]));
    }
    const pinocchio::SE3 oMtool = testing::frame_pose(model, q, frame_id(model, "tool"));
    worst = std::max(worst, max_abs_diff(oMtool.toHomogeneousMatrix(), expected.back()));
  }
  report(std::string(convention == DhConvention::kStandard ? "standard" : "modified") +
             " DH frames vs textbook product, max |ΔT|",
         worst);
  // Entries are O(1) (unit lengths); 8 products of O(1) matrices round to ~1e-15.
  EXPECT_LT(worst, 1e-13);
}

TEST(DhModel, StandardConventionIsTheTextbookProduct) {
  expect_textbook_kinematics(DhConvention::kStandard);
}

TEST(DhModel, ModifiedConventionIsTheTextbookProduct) {
  expect_textbook_kinematics(DhConvention::kModified);
}

TEST(DhModel, CarriesLimitsArmatureNamesAndFrames) {
  const DhTable table = testing::puma560_table();
  const pinocchio::Model model = build_dh_model(table);
  ASSERT_EQ(model.nq, 6);
  for (int i = 0; i < 6; ++i) {
    const DhLink& link = table.links[static_cast<std::size_t>(i)];
    EXPECT_EQ(model.names[static_cast<std::size_t>(i + 1)], "joint" + std::to_string(i + 1));
    EXPECT_EQ(model.lowerPositionLimit[i], link.lower);
    EXPECT_EQ(model.upperPositionLimit[i], link.upper);
    EXPECT_TRUE(std::isinf(model.velocityLimit[i]));
    EXPECT_DOUBLE_EQ(model.armature[i], link.motor_inertia * link.gear_ratio * link.gear_ratio);
    EXPECT_EQ(model.rotorGearRatio[i], link.gear_ratio);
  }
  EXPECT_EQ(model.frames[frame_id(model, "tool")].type, pinocchio::OP_FRAME);
  EXPECT_EQ(model.frames[frame_id(model, "link3")].type, pinocchio::BODY);
  EXPECT_EQ(model.frames[frame_id(model, "joint3")].type, pinocchio::JOINT);
  // Total mass: the links' masses, all appended.
  double mass = 0.0;
  for (const pinocchio::Inertia& Y : model.inertias) mass += Y.mass();
  EXPECT_NEAR(mass, 17.4 + 4.8 + 0.82 + 0.34 + 0.09, 1e-12);
}

// --- Corke's check values ----------------------------------------------------------------------

TEST(Puma560, MassMatrixMatchesTheToolboxAtQn) {
  const pinocchio::Model model = build_dh_model(testing::puma560_table());
  Eigen::VectorXd qn(6);
  qn << 0, kPi / 4, kPi, 0, kPi / 4, 0;
  const Eigen::MatrixXd M = testing::mass_matrix(model, qn);
  // The toolbox's values, printed to 4 decimals: rows 1 and 2 and the diagonal of joints 3–6.
  Eigen::VectorXd row1(6), row2(6), diagonal(4);
  row1 << 3.6594, -0.4044, 0.1006, -0.0025, 0, 0;
  row2 << -0.4044, 4.4137, 0.3509, 0, 0.0024, 0;
  diagonal << 0.9378, 0.1925, 0.1713, 0.1941;
  const double error = std::max({(M.row(0).transpose() - row1).cwiseAbs().maxCoeff(),
                                 (M.row(1).transpose() - row2).cwiseAbs().maxCoeff(),
                                 (M.diagonal().tail(4) - diagonal).cwiseAbs().maxCoeff()});
  report("PUMA 560 M(qn) vs toolbox (4 decimals), max |ΔM| kg m²", error);
  // Each entry, rounded to 4 decimals, is the toolbox's value.
  for (Eigen::Index j = 0; j < 6; ++j) {
    EXPECT_TRUE(rounds_to(M(0, j), row1[j])) << "M(0, " << j << ") = " << M(0, j);
    EXPECT_TRUE(rounds_to(M(1, j), row2[j])) << "M(1, " << j << ") = " << M(1, j);
  }
  for (Eigen::Index j = 0; j < 4; ++j) {
    EXPECT_TRUE(rounds_to(M(j + 2, j + 2), diagonal[j])) << "M(" << j + 2 << ", " << j + 2 << ")";
  }
  EXPECT_LT(max_abs_diff(M, M.transpose()), 1e-15);
}

TEST(Panda, FkineMatchesTheToolbox) {
  const pinocchio::Model model = build_dh_model(testing::panda_table());
  Eigen::VectorXd q(7);
  q << 1, 2, 3, 4, 5, 6, 7;
  const Eigen::Vector3d p = testing::frame_pose(model, q, frame_id(model, "tool")).translation();
  const double error = (p - Eigen::Vector3d(0.1372, 0.3246, 0.4436)).cwiseAbs().maxCoeff();
  report("Panda fkine(1..7) position vs toolbox (4 decimals), max |Δp| m", error);
  EXPECT_TRUE(rounds_to(p.x(), 0.1372) && rounds_to(p.y(), 0.3246) && rounds_to(p.z(), 0.4436))
      << p.transpose();
}

// --- The paper's 3R arm ------------------------------------------------------------------------

TEST(PaperArm, PositionIsTheClosedForm) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> length(0.2, 2.0), offset(-1.0, 1.0), angle(-kPi, kPi);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const double l2 = length(rng), l3 = length(rng), d = offset(rng), h = offset(rng);
    const pinocchio::Model model = build_dh_model(testing::paper_arm_table(l2, l3, d, h));
    Eigen::Vector3d q;
    for (int i = 2; i >= 0; --i) q[i] = angle(rng);  // last first, as tests::uniform_vector
    const double c1 = std::cos(q[0]), s1 = std::sin(q[0]), c2 = std::cos(q[1]), s2 = std::sin(q[1]),
                 c23 = std::cos(q[1] + q[2]), s23 = std::sin(q[1] + q[2]);
    const double r = l2 * c2 + l3 * c23;
    const Eigen::Vector3d p_closed(c1 * r - d, s1 * r, l2 * s2 + l3 * s23 + h);
    const Eigen::Vector3d p = testing::frame_pose(model, q, frame_id(model, "tool")).translation();
    worst = std::max(worst, (p - p_closed).cwiseAbs().maxCoeff());
  }
  report("paper 3R arm tool position vs closed form, max |Δp| m", worst);
  EXPECT_LT(worst, 1e-13);  // lengths and offsets <= 2 m: rounding ~1e-15
}

TEST(PaperArm, MassMatrixIsThePointMassMetric) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> length(0.2, 2.0), offset(-1.0, 1.0), angle(-kPi, kPi);
  double worst_jacobian = 0.0, worst_closed = 0.0, worst_unit = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    // Unit masses (the paper's), and every fourth trial other masses, to tell the points apart.
    const bool unit = trial % 4 != 0;
    const double m_elbow = unit ? 1.0 : 1.7, m_ee = unit ? 1.0 : 0.6;
    const double l2 = length(rng), l3 = length(rng);
    const double h = offset(rng), d = offset(rng);  // last first, as GCC evaluated the arguments
    const pinocchio::Model model =
        build_dh_model(testing::paper_arm_table(l2, l3, d, h, m_elbow, m_ee));
    Eigen::Vector3d q;
    for (int i = 2; i >= 0; --i) q[i] = angle(rng);  // last first, as tests::uniform_vector
    const Eigen::MatrixXd M = testing::mass_matrix(model, q);

    // Σ m Jᵀ J over the two point masses: the elbow is the origin of frame {3}, the end point the
    // tool frame's.
    const Eigen::MatrixXd J_elbow =
        testing::frame_jacobian(model, q, frame_id(model, "link3")).topRows(3);
    const Eigen::MatrixXd J_ee =
        testing::frame_jacobian(model, q, frame_id(model, "tool")).topRows(3);
    const Eigen::MatrixXd M_points =
        m_elbow * J_elbow.transpose() * J_elbow + m_ee * J_ee.transpose() * J_ee;
    worst_jacobian = std::max(worst_jacobian, max_abs_diff(M, M_points));

    // Closed form: with r = l2 c2 + l3 c23 (the distance from the waist axis),
    //   J_elbowᵀJ_elbow = diag(l2² c2², l2², 0),
    //   J_eeᵀJ_ee = [[r², 0, 0], [0, l2² + l3² + 2 l2 l3 c3, l3² + l2 l3 c3],
    //                [0, l3² + l2 l3 c3, l3²]].
    const double c2 = std::cos(q[1]), c3 = std::cos(q[2]), c23 = std::cos(q[1] + q[2]);
    const double r = l2 * c2 + l3 * c23;
    Eigen::Matrix3d elbow = Eigen::Vector3d(l2 * l2 * c2 * c2, l2 * l2, 0).asDiagonal();
    Eigen::Matrix3d ee;
    ee << r * r, 0, 0,                                                    //
        0, l2 * l2 + l3 * l3 + 2 * l2 * l3 * c3, l3 * l3 + l2 * l3 * c3,  //
        0, l3 * l3 + l2 * l3 * c3, l3 * l3;
    worst_closed = std::max(worst_closed, max_abs_diff(M, m_elbow * elbow + m_ee * ee));

    // The arc-length metric of the end effector for unit links: JᵀJ at l2 = l3 = 1.
    if (trial < 20) {
      const pinocchio::Model unit_arm = build_dh_model(testing::paper_arm_table(1, 1, 0.5, 0.5));
      const Eigen::MatrixXd J =
          testing::frame_jacobian(unit_arm, q, frame_id(unit_arm, "tool")).topRows(3);
      Eigen::Matrix3d metric;
      metric << (c2 + c23) * (c2 + c23), 0, 0,  //
          0, 2 + 2 * c3, 1 + c3,                //
          0, 1 + c3, 1;
      worst_unit = std::max(worst_unit, max_abs_diff(J.transpose() * J, metric));
    }
  }
  report("paper 3R arm M vs Σ m JᵀJ (Pinocchio Jacobians), max |ΔM|", worst_jacobian);
  report("paper 3R arm M vs closed form, max |ΔM|", worst_closed);
  report("paper 3R arm unit-link JᵀJ vs [[(c2+c23)²,0,0],[0,2+2c3,1+c3],[0,1+c3,1]]", worst_unit);
  // Entries up to (l2 + l3)² m <= 16 · 1.7: rounding ~1e-14 at most.
  EXPECT_LT(worst_jacobian, 1e-13);
  EXPECT_LT(worst_closed, 1e-13);
  EXPECT_LT(worst_unit, 1e-13);
}

// --- build_chain_model ---------------------------------------------------------------------------

TEST(ChainModel, GeometryIsTheDocumentedDhTable) {
  std::mt19937 rng(11);
  for (const int n : {1, 2, 7}) {
    const pinocchio::Model model = build_chain_model(n);
    ASSERT_EQ(model.nq, n);
    ASSERT_EQ(model.nv, n);
    DhTable table;
    for (int i = 0; i < n; ++i) {
      DhLink link;
      link.a = 1.0 / n;
      link.d = 0.1 / n;
      link.alpha = (i % 2 == 0 ? kPi : -kPi) / 2;
      table.links.push_back(link);
    }
    const Eigen::VectorXd q = testing::random_configuration(model, rng);
    const pinocchio::SE3 oMtool = testing::frame_pose(model, q, frame_id(model, "tool"));
    EXPECT_LT(max_abs_diff(oMtool.toHomogeneousMatrix(), testing::dh_frame_poses(table, q).back()),
              1e-14);
    double mass = 0.0;
    for (const pinocchio::Inertia& Y : model.inertias) mass += Y.mass();
    EXPECT_NEAR(mass, 1.0, 1e-14);
    EXPECT_TRUE(std::isinf(model.upperPositionLimit[0]));
  }
  // Straight at q = 0: the tip at x = 1 m, the d offsets zigzag along z0 and −y0 (3 + 2 of them).
  const pinocchio::Model chain = build_chain_model(5);
  const Eigen::Vector3d p =
      testing::frame_pose(chain, Eigen::VectorXd::Zero(5), frame_id(chain, "tool")).translation();
  EXPECT_LT((p - Eigen::Vector3d(1.0, -0.04, 0.06)).norm(), 1e-15);
  EXPECT_THROW(build_chain_model(0), std::invalid_argument);
}

TEST(ChainModel, OneLinkIsARodAboutItsEnd) {
  // A solid rod (m = 1, L = 1, r = 0.1) turning about an axis through one end, perpendicular to
  // it: I = m r²/4 + m L²/3.
  const pinocchio::Model model = build_chain_model(1);
  const double expected = 0.01 / 4 + 1.0 / 3;
  for (const double q : {0.0, 1.0, -2.5}) {
    EXPECT_NEAR(testing::mass_matrix(model, Eigen::VectorXd::Constant(1, q))(0, 0), expected,
                1e-15);
  }
}

TEST(ChainModel, MassMatrixIsWellConditionedForAba) {
  std::mt19937 rng(13);
  for (const int n : {10, 50, 100, 200}) {
    const pinocchio::Model model = build_chain_model(n);
    double worst_condition = 0.0, worst_aba = 0.0;
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::VectorXd q = testing::random_configuration(model, rng);
      const Eigen::VectorXd v = Eigen::VectorXd::Random(n), a = Eigen::VectorXd::Random(n);
      const Eigen::VectorXd eigenvalues =
          Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(testing::mass_matrix(model, q),
                                                         Eigen::EigenvaluesOnly)
              .eigenvalues();
      ASSERT_GT(eigenvalues.minCoeff(), 0.0);
      const double condition = eigenvalues.maxCoeff() / eigenvalues.minCoeff();
      worst_condition = std::max(worst_condition, condition);
      report("chain n = " + std::to_string(n) + " cond(M) at random q", condition);
      // aba(q, v, rnea(q, v, a)) = a: forward dynamics recovers the accelerations.
      const Eigen::VectorXd tau = testing::inverse_dynamics(model, q, v, a);
      const Eigen::VectorXd a_aba = testing::forward_dynamics(model, q, v, tau);
      worst_aba = std::max(worst_aba, (a_aba - a).cwiseAbs().maxCoeff());
    }
    report("chain n = " + std::to_string(n) + " max |aba(rnea(a)) − a|", worst_aba);
    // Relative accuracy ~ cond(M) · eps; |a| <= 1. Bound cond(M) so that ABA keeps 1e-6.
    EXPECT_LT(worst_condition, 1e9);
    EXPECT_LT(worst_aba, 1e-6);
  }
}

}  // namespace
}  // namespace geo::multibody
