// The SVD-based weighted damped inverse against both closed forms of docs/controller.md, its
// lambda -> 0 limit, variable damping, frozen joints and the null-space projector.
#include <cmath>
#include <random>

#include <Eigen/Dense>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "controller/weighted_dls.h"

namespace capsim::controller {
namespace {

// Entries ~1, condition numbers < 1e3: the normal-equation closed forms lose ~cond^2 eps ~ 1e-10
// relative at worst; 1e-9 relative catches any formula error (which is O(1)).
constexpr double kClosedFormTolerance = 1e-9;

Eigen::MatrixXd RandomMatrix(int rows, int cols, std::mt19937_64* rng) {
  std::normal_distribution<double> g(0, 1);
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) m(i, j) = g(*rng);
  return m;
}

Eigen::VectorXd RandomPositive(int n, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> u(0.2, 5.0);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = u(*rng);
  return v;
}

Vector6d RandomTask(std::mt19937_64* rng) { return RandomMatrix(6, 1, rng); }

// 6 x n of rank r.
Eigen::MatrixXd RandomRankDeficient(int n, int r, std::mt19937_64* rng) {
  return RandomMatrix(6, r, rng) * RandomMatrix(r, n, rng);
}

Eigen::VectorXd SolveWith(const Eigen::MatrixXd& J, const Vector6d& w_x, const Eigen::VectorXd& w_q,
                          const DampingParams& damping, const Vector6d& x) {
  WeightedDls dls(static_cast<int>(J.cols()));
  dls.Compute(J, w_x, w_q.cwiseInverse(), damping);
  Eigen::VectorXd q_dot(J.cols());
  dls.Solve(x, q_dot);
  return q_dot;
}

TEST(WeightedDls, EqualsBothClosedFormsForFullAndDeficientRank) {
  std::mt19937_64 rng(11);
  for (int n : {4, 6, 7, 9}) {
    for (int rank : {n < 6 ? n : 6, 5, 3}) {
      const Eigen::MatrixXd J = RandomRankDeficient(n, rank, &rng);
      const Vector6d w_x = RandomPositive(6, &rng);
      const Eigen::VectorXd w_q = RandomPositive(n, &rng);
      const Vector6d x = RandomTask(&rng);
      DampingParams damping;
      damping.lambda = 0.3;
      damping.task_rank = n < 6 ? n : 6;
      const Eigen::VectorXd q_dot = SolveWith(J, w_x, w_q, damping, x);
      const double l2 = damping.lambda * damping.lambda;
      const Eigen::MatrixXd Wx = w_x.asDiagonal(), Wq = w_q.asDiagonal();
      // joint-space form (J^T W_x J + lambda^2 W_q)^-1 J^T W_x x
      const Eigen::VectorXd joint_form =
          (J.transpose() * Wx * J + l2 * Wq).ldlt().solve(J.transpose() * Wx * x);
      // task-space form W_q^-1 J^T (J W_q^-1 J^T + lambda^2 W_x^-1)^-1 x
      const Eigen::MatrixXd Wq_inv = w_q.cwiseInverse().asDiagonal();
      const Eigen::MatrixXd Wx_inv = w_x.cwiseInverse().asDiagonal();
      const Eigen::VectorXd task_form =
          Wq_inv * J.transpose() * (J * Wq_inv * J.transpose() + l2 * Wx_inv).ldlt().solve(x);
      EXPECT_LT((q_dot - joint_form).norm(), kClosedFormTolerance * joint_form.norm())
          << "n " << n << " rank " << rank;
      EXPECT_LT((q_dot - task_form).norm(), kClosedFormTolerance * task_form.norm())
          << "n " << n << " rank " << rank;
    }
  }
}

// Away from singularities each singular direction is scaled by s^2 / (s^2 + lambda^2) against J^+,
// so |J^#_lambda x - J^+ x| <= (lambda / s_min)^2 |J^+ x|: the error falls as lambda^2 to roundoff
// (cond eps ~ 1e-14 here).
TEST(WeightedDls, TendsToPlainPseudoInverseAsLambdaVanishes) {
  std::mt19937_64 rng(5);
  for (int n : {6, 7}) {
    const Eigen::MatrixXd J = RandomMatrix(6, n, &rng);
    const double s_min = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues()(5);
    ASSERT_GT(s_min, 1e-3);  // away from singularities
    const Vector6d x = RandomTask(&rng);
    const Eigen::VectorXd exact = J.completeOrthogonalDecomposition().pseudoInverse() * x;
    for (double lambda : {1e-1, 1e-2, 1e-3, 1e-4, 1e-6, 1e-8}) {
      DampingParams damping;
      damping.lambda = lambda;
      const Eigen::VectorXd q_dot =
          SolveWith(J, Vector6d::Ones(), Eigen::VectorXd::Ones(n), damping, x);
      const double error = (q_dot - exact).norm() / exact.norm();
      EXPECT_LE(error, std::pow(lambda / s_min, 2) + 1e-12) << "lambda " << lambda;
    }
  }
}

// The weighted inverse tends to the weighted minimum-norm solution W_q^-1 J^T (J W_q^-1 J^T)^-1 x
// (for W_x irrelevant when J has full row rank): the limit the paper's weighting intends.
TEST(WeightedDls, TendsToWeightedMinimumNormSolutionAsLambdaVanishes) {
  std::mt19937_64 rng(6);
  const Eigen::MatrixXd J = RandomMatrix(6, 8, &rng);
  const Eigen::VectorXd w_q = RandomPositive(8, &rng);
  const Vector6d x = RandomTask(&rng);
  const Eigen::MatrixXd Wq_inv = w_q.cwiseInverse().asDiagonal();
  const Eigen::VectorXd exact = Wq_inv * J.transpose() * (J * Wq_inv * J.transpose()).ldlt().solve(x);
  DampingParams damping;
  damping.lambda = 1e-7;
  const Eigen::VectorXd q_dot = SolveWith(J, RandomPositive(6, &rng), w_q, damping, x);
  EXPECT_LT((q_dot - exact).norm(), 1e-9 * exact.norm());
}

TEST(WeightedDls, VariableDampingGrowsAsSmallestSingularValueFalls) {
  std::mt19937_64 rng(8);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(RandomMatrix(6, 6, &rng),
                                        Eigen::ComputeFullU | Eigen::ComputeFullV);
  DampingParams damping;
  damping.lambda = 0.01;
  damping.variable = true;
  damping.epsilon = 0.1;
  damping.lambda_max = 0.5;
  double previous = 0;
  for (double s_min : {1.0, 0.1, 0.05, 0.01, 0.0}) {
    Vector6d s;
    s << 3, 2, 1.5, 1.2, 1.1, s_min;
    const Eigen::MatrixXd J = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
    WeightedDls dls(6);
    dls.Compute(J, Vector6d::Ones(), Eigen::VectorXd::Ones(6), damping);
    EXPECT_NEAR(dls.sigma_task_min(), s_min, 1e-12);
    const double r = s_min < damping.epsilon ? s_min / damping.epsilon : 1.0;
    const double expected =
        std::sqrt(damping.lambda * damping.lambda +
                  damping.lambda_max * damping.lambda_max * (1 - r * r));
    EXPECT_NEAR(dls.lambda(), expected, 1e-12) << "s_min " << s_min;
    EXPECT_GE(dls.lambda(), previous);
    previous = dls.lambda();
  }
  EXPECT_NEAR(previous, std::hypot(damping.lambda, damping.lambda_max), 1e-12);
}

// The damped step is bounded by |x| / (2 lambda) in the weighted norms, even at exact rank loss.
TEST(WeightedDls, StepStaysBoundedAtRankLoss) {
  std::mt19937_64 rng(9);
  const Eigen::MatrixXd J = RandomRankDeficient(6, 5, &rng);
  DampingParams damping;
  damping.lambda = 0.05;
  damping.task_rank = 6;
  const Vector6d x = RandomTask(&rng);
  const Eigen::VectorXd q_dot = SolveWith(J, Vector6d::Ones(), Eigen::VectorXd::Ones(6), damping, x);
  EXPECT_LE(q_dot.norm(), x.norm() / (2 * damping.lambda) * (1 + 1e-12));
  WeightedDls dls(6);
  dls.Compute(J, Vector6d::Ones(), Eigen::VectorXd::Ones(6), damping);
  EXPECT_EQ(dls.numerical_rank(), 5);
  EXPECT_LT(dls.sigma_task_min(), 1e-12 * dls.sigma_max());
}

TEST(WeightedDls, ZeroInverseWeightFreezesJoint) {
  std::mt19937_64 rng(10);
  const Eigen::MatrixXd J = RandomMatrix(6, 7, &rng);
  Eigen::VectorXd w_q_inv = Eigen::VectorXd::Ones(7);
  w_q_inv(3) = 0;
  WeightedDls dls(7);
  DampingParams damping;
  damping.lambda = 0.1;
  dls.Compute(J, Vector6d::Ones(), w_q_inv, damping);
  Eigen::VectorXd q_dot(7);
  dls.Solve(RandomTask(&rng), q_dot);
  EXPECT_EQ(q_dot(3), 0.0);
  EXPECT_GT(q_dot.norm(), 0.0);
}

// (I - J^+ J) z is annihilated by J to roundoff (|J| |z| eps ~ 1e-15; 1e-12 relative bound) and
// is a projection (applying it twice changes nothing).
TEST(WeightedDls, NullSpaceProjectionIsAnnihilatedByJAndIdempotent) {
  std::mt19937_64 rng(12);
  for (int n : {6, 7}) {
    const Eigen::MatrixXd J = RandomRankDeficient(n, 5, &rng);
    WeightedDls dls(n);
    DampingParams damping;
    damping.lambda = 0.5;  // the projector must not depend on the damping
    dls.Compute(J, RandomPositive(6, &rng), RandomPositive(n, &rng).cwiseInverse(), damping);
    const Eigen::VectorXd z = RandomMatrix(n, 1, &rng);
    Eigen::VectorXd Pz(n), PPz(n);
    dls.ProjectToNullSpace(z, Pz);
    dls.ProjectToNullSpace(Pz, PPz);
    EXPECT_LT((J * Pz).norm(), 1e-12 * J.norm() * z.norm());
    EXPECT_LT((PPz - Pz).norm(), 1e-12 * z.norm());
    EXPECT_GT(Pz.norm(), 1e-3 * z.norm());  // the null space (dimension n - 5) is not empty
  }
}

TEST(DampingParams, RejectsBadFieldsNamingThem) {
  DampingParams d;
  d.lambda = -1;
  EXPECT_STREQ(ValidateDampingParams(d, 6), "damping.lambda: expected a finite value >= 0");
  d = DampingParams();
  d.variable = true;
  EXPECT_THAT(ValidateDampingParams(d, 6), ::testing::HasSubstr("damping.epsilon"));
  d = DampingParams();
  d.task_rank = 7;
  EXPECT_THAT(ValidateDampingParams(d, 6), ::testing::HasSubstr("damping.task_rank"));
  EXPECT_STREQ(ValidateDampingParams(DampingParams(), 6), "");
}

}  // namespace
}  // namespace capsim::controller
