// Incremental principal component analysis (the paper's state-space
// reduction, section III, eqs. 15-16, Fig. 3 and Algorithm 1).
//
// The algorithm of Ross et al. (2008), "Incremental learning for robust
// visual tracking", as scikit-learn's IncrementalPCA implements it: the
// per-feature mean and variance are merged batch by batch (Chan et al.), and
// the new basis is the SVD of the stacked matrix
//     [ diag(S) V^T ; X_batch - mean_batch ; mean correction row ],
// where S, V are the singular values and components kept so far and the
// correction row is sqrt(n_seen n_batch / n_total) (mean_seen - mean_batch).
// Names and meanings follow scikit-learn (components_, mean_, var_,
// explained_variance_, explained_variance_ratio_, singular_values_,
// noise_variance_, n_components_, n_samples_seen_), and the results match it
// fed the same batches (components up to sign; tests/python/test_pca.py).
//
// The SVD is computed from the Gram matrix of the stacked matrix (A^T A when
// it is tall, A A^T when it is wide) with OpenBLAS syrk/gemm and a LAPACK
// symmetric eigensolver, which is exact in exact arithmetic and several times
// cheaper than a direct SVD; singular values below ~1e-7 of the largest lose
// relative accuracy (their components are completed to an orthonormal set).
//
// Component selection (PcaOptions, at most one of):
//   n_components  a fixed count (scikit-learn's n_components);
//   fraction      a fraction of the features, ceil(fraction * n_features)
//                 components (the paper's "22% of features");
//   variance      the fewest components whose explained-variance ratio,
//                 relative to the total variance of all data seen, reaches
//                 the target (the paper's 99.5%).
//   none          min(first batch samples, n_features), like scikit-learn's
//                 n_components=None.
// With `variance` the internal basis keeps min(first batch samples,
// n_features) components (as `none` does) and the count is re-selected after
// every partial fit, so it can grow or shrink as data arrive; Freeze() fixes
// the count (the basis keeps updating) once an agent depends on it.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

namespace uavrelay {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct PcaOptions {
  std::optional<int> n_components;  // >= 1
  std::optional<double> fraction;   // in (0, 1]
  std::optional<double> variance;   // in (0, 1]

  // Throws std::invalid_argument naming the field: more than one selection,
  // a count < 1, a target outside (0, 1].
  void Validate() const;
};

class IncrementalPCA {
 public:
  explicit IncrementalPCA(PcaOptions options = {});

  // Updates the basis with a batch (rows = samples, columns = features).
  // Throws std::invalid_argument for non-finite values, an empty batch, a
  // feature count that differs from the fitted one, a component count larger
  // than the features or than the batch's samples.
  void PartialFit(const Eigen::Ref<const RowMatrixXd>& x);

  // Partial fits over consecutive batches of batch_size rows (0: 5 *
  // n_features, scikit-learn's default); a last batch smaller than the
  // component count is merged into the previous one, as scikit-learn does.
  void Fit(const Eigen::Ref<const RowMatrixXd>& x, int batch_size = 0);

  // Scores (x - mean) V_k^T, shape (samples, n_components). Throws
  // uavrelay::NotFittedError before any fit, std::invalid_argument for a feature
  // count that differs or non-finite values.
  RowMatrixXd Transform(const Eigen::Ref<const RowMatrixXd>& x) const;
  // Reconstruction z V_k + mean, shape (samples, n_features).
  RowMatrixXd InverseTransform(const Eigen::Ref<const RowMatrixXd>& z) const;

  // Fixes n_components() at its current value; later partial fits update the
  // basis but not the count. Throws uavrelay::NotFittedError before any fit.
  void Freeze();
  bool frozen() const { return frozen_; }
  bool fitted() const { return n_samples_seen_ > 0; }

  const PcaOptions& options() const { return options_; }
  int n_components() const { return n_components_; }
  int n_features() const { return n_features_; }
  std::int64_t n_samples_seen() const { return n_samples_seen_; }

  // The kept components (n_components x n_features) and their statistics.
  RowMatrixXd components() const;
  Eigen::VectorXd explained_variance() const;
  Eigen::VectorXd explained_variance_ratio() const;
  Eigen::VectorXd singular_values() const;
  double noise_variance() const { return noise_variance_; }
  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::VectorXd& var() const { return var_; }

  // The whole internal basis (n_internal >= n_components rows), as the
  // stacked SVD left it; `variance` selection chooses among these.
  const RowMatrixXd& basis() const { return basis_; }
  // Explained-variance ratios of every singular value of the last SVD.
  const Eigen::VectorXd& all_explained_variance_ratio() const { return all_ratio_; }

  // Float32 copies of the kept components and mean for fast transforms.
  const RowMatrixXf& components_f() const { return components_f_; }
  const Eigen::VectorXf& mean_f() const { return mean_f_; }

  // A small versioned binary file (magic, version, options, state,
  // checksum), written atomically. Load throws uavrelay::Error naming the
  // path for a missing, truncated, corrupt or other-version file.
  void Save(const std::string& path) const;
  static IncrementalPCA Load(const std::string& path);

 private:
  friend class PcaStateIo;
  void SelectComponents(int batch_samples);
  void RequireFitted(const char* what) const;

  PcaOptions options_;
  bool frozen_ = false;
  int n_features_ = 0;
  int n_internal_ = 0;    // rows of basis_
  int n_components_ = 0;  // selected, <= n_internal_
  std::int64_t n_samples_seen_ = 0;
  Eigen::VectorXd mean_, var_;
  RowMatrixXd basis_;             // n_internal_ x n_features_
  Eigen::VectorXd singular_;      // n_internal_
  Eigen::VectorXd all_variance_;  // every singular value of the last SVD
  Eigen::VectorXd all_ratio_;
  double noise_variance_ = 0.0;
  RowMatrixXf components_f_;
  Eigen::VectorXf mean_f_;
  // Workspace reused across partial fits (avoids page faults on big
  // matrices); not part of the state.
  RowMatrixXd stacked_, gram_, vt_;
};

}  // namespace uavrelay
