#pragma once
// CMA-ES, the covariance matrix adaptation evolution strategy, on the unit cube: a
// (mu/mu_w, lambda)-ES with cumulative step-size adaptation (CSA), rank-one and rank-mu
// covariance updates with the default negative ("active") weights, and IPOP or BIPOP
// restarts. The equations and default constants are those of Hansen, "The CMA Evolution
// Strategy: A Tutorial", arXiv:1604.00772 (2016/2023), Table 1 and the algorithm summary
// ("eq." below refers to it); the restart rules are Auger & Hansen (CEC 2005, IPOP) and
// Hansen (GECCO BBOB 2009, BIPOP). docs/optimizers.md#cma-es has the full account.
//
// One generation (CmaesCore):
//   z_k ~ N(0, I), y_k = B D z_k, x_k = m + sigma y_k       (k = 1..lambda, eq. 38-40)
//   evaluate reflect(x_k) (bound handling below); rank by cost (ties: lower k first)
//   <y>_w = sum_{i<=mu} w_i y_{i:lambda};  m <- m + c_m sigma <y>_w          (eq. 41)
//   p_s <- (1 - c_s) p_s + sqrt(c_s (2 - c_s) mu_eff) C^(-1/2) <y>_w         (eq. 43)
//   sigma <- sigma exp(c_s / d_s (|p_s| / E|N(0,I)| - 1))                   (eq. 44)
//   h_s = [|p_s| / sqrt(1 - (1 - c_s)^(2 (g + 1))) < (1.4 + 2 / (n + 1)) E|N(0,I)|]
//   p_c <- (1 - c_c) p_c + h_s sqrt(c_c (2 - c_c) mu_eff) <y>_w              (eq. 45)
//   w°_i = w_i for w_i >= 0, else w_i n / |C^(-1/2) y_{i:lambda}|^2          (eq. 46)
//   C <- (1 + c_1 delta(h_s) - c_1 - c_mu sum w_j) C + c_1 p_c p_c^T
//        + c_mu sum_i w°_i y_{i:lambda} y_{i:lambda}^T,  delta = (1 - h_s) c_c (2 - c_c)  (eq. 47)
// with g the number of generations before this one; then C is symmetrised and decomposed
// (Eigen::SelfAdjointEigenSolver) into B D^2 B^T, eigenvalues floored at 1e-300.
// Flat fitness (the best and the ceil(0.7 lambda)-th cost equal) multiplies sigma by
// exp(0.2 + c_s / d_s), as the tutorial's reference code does.
//
// Bound handling: mirroring. The strategy itself is unconstrained; a sample x is evaluated
// at reflect(x), x folded into [0, 1] at the faces (period 2: reflect(-0.1) = 0.1,
// reflect(1.2) = 0.8, reflect(2.3) = 0.3). So CMA-ES runs on the periodic, mirror-symmetric
// extension of the objective, every evaluated point is inside the cube, no sample is wasted
// or resampled, and an optimum on a face is approached from both sides. The mean is kept in
// [-0.5, 1.5) by translations of 2 (an exact symmetry of the extension); the best point
// reported is the evaluated (reflected) one.
//
// Restarts: a run ends when one of the tutorial's termination criteria holds (tol_fun:
// the best costs of the last 10 + ceil(30 n / lambda) generations and the current costs
// lie within tol_fun; tol_x: sigma max(|p_c|, sqrt(diag C)) < tol_x; no effect of a
// 0.1-sigma step along an axis or 0.2-sigma in a coordinate on the mean; cond(C) > 1e14;
// sigma max(D) > 10, i.e. ten cube widths, where mirroring makes samples uniform anyway).
//   restarts = "none"   the optimizer returns (StopReason::Converged, the criterion named).
//   restarts = "ipop"   restart with lambda doubled, sigma = sigma0, from a uniform point.
//   restarts = "bipop"  after the first run (default lambda0, counted in the large regime),
//     each restart goes to the regime that has used fewer evaluations so far: large,
//     lambda = 2^i lambda0 (i counts large restarts), sigma0; or small,
//     lambda = floor(lambda0 (lambda_large / (2 lambda0))^(U^2)), sigma = sigma0 10^(-2 U'),
//     with lambda_large the last large lambda; both from a uniform point.
// max_restarts bounds the restarts (BIPOP: the large ones); past it the run ends as
// Converged. The first run starts at x0 (tuning: the base gains), or the cube's centre.
//
// Determinism: every random number comes from one Rng(seed), in this order: per run start
// after the first, for a small BIPOP regime U then U', then the n uniforms of the start
// point; per generation lambda x n normals (sample by sample, coordinate by coordinate). The
// points asked are a function of the seed and the costs told, so runs are identical at any
// thread count and resume by replay (tuner/evaluation/checkpoint.hpp). A generation that would exceed
// max_evaluations is not started.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/enum_table.hpp"
#include "tuner/optimizers/optimizer.hpp"

namespace quadtune {

class Rng;

namespace schema {
template <class S>
struct Schema;
}

enum class CmaesRestarts { None, Ipop, Bipop };
[[nodiscard]] const EnumTable<CmaesRestarts>& cmaes_restarts_table();

struct CmaesOptions {
  double sigma0 = 0.2;   ///< initial step size, in unit-cube coordinates, in (0, 1]
  int lambda = 0;        ///< population of the first run; 0 = 4 + floor(3 ln n); else >= 4
  CmaesRestarts restarts = CmaesRestarts::Bipop;
  int max_restarts = 9;  ///< restarts after the first run (BIPOP: large ones)
  double tol_fun = 1e-12;  ///< a run ends when its recent costs lie within this
  double tol_x = 1e-12;    ///< a run ends when its steps are below this (unit cube)

  /// "optimizer.<field> = <value>: ..." (cmaes_options_schema()).
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// The smallest population accepted (lambda = 0 aside): fewer leaves mu = 1 and no
/// negative weight, so the rank-mu update degenerates.
inline constexpr int kCmaesMinLambda = 4;

/// 4 + floor(3 ln n) (eq. 48).
[[nodiscard]] int cmaes_default_lambda(int dim);
/// The first run's population: options.lambda, or the default for `dim`.
[[nodiscard]] int cmaes_first_lambda(const CmaesOptions& options, int dim);

/// CMA-ES's keys of the [optimizer] table.
[[nodiscard]] const schema::Schema<CmaesOptions>& cmaes_options_schema();

/// The strategy parameters of Table 1 for dimension n and population lambda.
struct CmaesParameters {
  int n = 0;
  int lambda = 0;
  int mu = 0;               ///< floor(lambda / 2)
  Eigen::VectorXd weights;  ///< w_1..w_lambda: positive sum 1, negative sum -alpha_min
  double mu_eff = 0.0;
  double mu_eff_minus = 0.0;
  double c_sigma = 0.0;
  double d_sigma = 0.0;
  double c_c = 0.0;
  double c_1 = 0.0;
  double c_mu = 0.0;
  double c_m = 1.0;
  double chi_n = 0.0;       ///< E|N(0, I)| ~ sqrt(n) (1 - 1/(4n) + 1/(21 n^2))
};
[[nodiscard]] CmaesParameters cmaes_parameters(int n, int lambda);

/// x folded into [0, 1] by mirroring at the faces (period 2).
[[nodiscard]] double cmaes_reflect(double x);

/// One CMA-ES run: the ask/tell core. Knows nothing of budgets or restarts.
class CmaesCore {
 public:
  CmaesCore(const Eigen::VectorXd& mean, double sigma, int lambda);

  /// Draws lambda samples (genotypes x_k, unbounded) from `rng`: n normals per sample.
  const std::vector<Eigen::VectorXd>& ask(Rng& rng);
  /// The points to evaluate: reflect(x_k), inside the unit cube.
  [[nodiscard]] std::vector<Eigen::VectorXd> phenotypes() const;
  /// Updates from the costs of the last ask() (NaN = +inf).
  void tell(const std::vector<double>& costs);
  /// Updates from given genotypes and costs (tests: a hand-checked step).
  void tell(const std::vector<Eigen::VectorXd>& samples, const std::vector<double>& costs);

  /// The termination criterion that ends this run ("tol_fun", ...), if one holds.
  [[nodiscard]] std::optional<std::string> should_end(double tol_fun, double tol_x) const;

  [[nodiscard]] const CmaesParameters& parameters() const { return p_; }
  [[nodiscard]] const Eigen::VectorXd& mean() const { return mean_; }
  [[nodiscard]] double sigma() const { return sigma_; }
  [[nodiscard]] const Eigen::MatrixXd& covariance() const { return C_; }
  [[nodiscard]] const Eigen::VectorXd& p_sigma() const { return p_sigma_; }
  [[nodiscard]] const Eigen::VectorXd& p_c() const { return p_c_; }
  [[nodiscard]] long generation() const { return generation_; }
  [[nodiscard]] bool last_h_sigma() const { return h_sigma_; }
  [[nodiscard]] bool last_flat() const { return flat_; }

 private:
  void decompose();

  CmaesParameters p_;
  Eigen::VectorXd mean_;
  double sigma_;
  Eigen::MatrixXd C_, B_, inv_sqrt_C_;
  Eigen::VectorXd D_;  ///< square roots of C's eigenvalues
  Eigen::VectorXd p_sigma_, p_c_;
  long generation_ = 0;
  bool h_sigma_ = true;
  bool flat_ = false;
  bool numerical_trouble_ = false;
  std::vector<Eigen::VectorXd> samples_;
  std::vector<double> best_history_;  ///< best cost of each generation
  std::vector<double> last_costs_;
};

/// How a CmaesSearch run went, for tests and logs.
struct CmaesRunInfo {
  int lambda = 0;
  double sigma0 = 0.0;
  bool large = true;        ///< BIPOP regime (IPOP and none: always large)
  long evaluations = 0;
  std::string ended_by;     ///< termination criterion; empty when the optimizer stopped it
};

class CmaesSearch final : public Optimizer {
 public:
  /// Throws std::invalid_argument when the options are invalid.
  CmaesSearch(CmaesOptions options, std::uint64_t seed);

  [[nodiscard]] std::string name() const override { return "cmaes"; }
  /// Throws std::invalid_argument for a max_evaluations below one generation.
  [[nodiscard]] OptimizerResult minimize(const BatchObjective& objective, int dim,
                                         const std::optional<Eigen::VectorXd>& x0_unit,
                                         const StopCriteria& stop, const RunHooks& hooks) override;

  /// The runs of the last minimize() (the first run and each restart).
  [[nodiscard]] const std::vector<CmaesRunInfo>& runs() const { return runs_; }
  [[nodiscard]] const CmaesOptions& options() const { return options_; }

 private:
  CmaesOptions options_;
  std::uint64_t seed_;
  std::vector<CmaesRunInfo> runs_;
};

}  // namespace quadtune
