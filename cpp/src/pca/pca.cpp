// IncrementalPCA: batch updates (Ross et al. 2008, scikit-learn's algorithm)
// with the stacked-matrix SVD computed through its Gram matrix.
#include "uavrelay/pca/pca.hpp"

#include <cblas.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "uavrelay/error.hpp"

extern "C" {
// LAPACK symmetric eigensolver (divide and conquer), Fortran ABI.
void dsyevd_(const char* jobz, const char* uplo, const int* n, double* a, const int* lda, double* w,
             double* work, const int* lwork, int* iwork, const int* liwork, int* info,
             std::size_t jobz_len, std::size_t uplo_len);
}

namespace uavrelay {

void PcaOptions::Validate() const {
  const int set = n_components.has_value() + fraction.has_value() + variance.has_value();
  if (set > 1) {
    throw std::invalid_argument("pca: set at most one of n_components, fraction, variance; got " +
                                std::to_string(set));
  }
  if (n_components && *n_components < 1) {
    throw std::invalid_argument("n_components: must be >= 1, got " + std::to_string(*n_components));
  }
  if (fraction && !(*fraction > 0.0 && *fraction <= 1.0)) {
    throw std::invalid_argument("fraction: must be in (0, 1], got " + FormatValue(*fraction));
  }
  if (variance && !(*variance > 0.0 && *variance <= 1.0)) {
    throw std::invalid_argument("variance: must be in (0, 1], got " + FormatValue(*variance));
  }
}

IncrementalPCA::IncrementalPCA(PcaOptions options) : options_(options) { options_.Validate(); }

namespace {

void RequireFiniteMatrix(const Eigen::Ref<const RowMatrixXd>& x, const char* name) {
  if (x.allFinite()) return;
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    for (Eigen::Index j = 0; j < x.cols(); ++j) {
      if (!std::isfinite(x(i, j))) {
        throw std::invalid_argument(std::string(name) + ": must be finite, got " +
                                    FormatValue(x(i, j)) + " at row " + std::to_string(i) +
                                    ", column " + std::to_string(j));
      }
    }
  }
}

// Eigen-decomposition of a symmetric n x n matrix (row-major, upper triangle
// filled); returns eigenvalues descending and eigenvectors as rows of `a`
// in the same order.
Eigen::VectorXd SymmetricEigen(RowMatrixXd* a) {
  const int n = static_cast<int>(a->rows());
  Eigen::VectorXd w(n);
  int info = 0, lwork = -1, liwork = -1, iwork_query = 0;
  double work_query = 0.0;
  // Row-major upper == column-major lower.
  dsyevd_("V", "L", &n, a->data(), &n, w.data(), &work_query, &lwork, &iwork_query, &liwork, &info,
          1, 1);
  lwork = static_cast<int>(work_query);
  liwork = iwork_query;
  std::vector<double> work(std::max(1, lwork));
  std::vector<int> iwork(std::max(1, liwork));
  dsyevd_("V", "L", &n, a->data(), &n, w.data(), work.data(), &lwork, iwork.data(), &liwork, &info,
          1, 1);
  if (info != 0) {
    throw Error("IncrementalPCA: LAPACK dsyevd failed to converge (info " + std::to_string(info) +
                ")");
  }
  // Column-major eigenvectors are the rows of the row-major buffer;
  // reverse to descending order.
  a->colwise().reverseInPlace();
  return w.reverse();
}

// The leading `keep` right singular vectors (rows of *vt) and all min(m, f)
// singular values of the m x f matrix a, as numpy.linalg.svd(a,
// full_matrices=False) would give them, computed from the Gram matrix.
// *gram is workspace.
void GramSvd(const RowMatrixXd& a, int keep, RowMatrixXd* gram, RowMatrixXd* vt,
             Eigen::VectorXd* s) {
  const int m = static_cast<int>(a.rows());
  const int f = static_cast<int>(a.cols());
  if (m >= f) {
    gram->resize(f, f);
    cblas_dsyrk(CblasRowMajor, CblasUpper, CblasTrans, f, m, 1.0, a.data(), f, 0.0, gram->data(),
                f);
    const Eigen::VectorXd w = SymmetricEigen(gram);
    *s = w.cwiseMax(0.0).cwiseSqrt();
    vt->resize(keep, f);
    *vt = gram->topRows(keep);
    return;
  }
  gram->resize(m, m);
  cblas_dsyrk(CblasRowMajor, CblasUpper, CblasNoTrans, m, f, 1.0, a.data(), f, 0.0, gram->data(),
              m);
  const Eigen::VectorXd w = SymmetricEigen(gram);  // rows: u_i^T
  *s = w.cwiseMax(0.0).cwiseSqrt();
  vt->resize(keep, f);
  // V^T = diag(1/s) U^T A, for the leading rows only.
  cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, keep, f, m, 1.0, gram->data(), m, a.data(),
              f, 0.0, vt->data(), f);
  const double s_max = s->size() ? (*s)(0) : 0.0;
  const double null_tol = s_max * 1e-10;
  const double refine_tol = s_max * 1e-3;
  for (int i = 0; i < keep; ++i) {
    if ((*s)(i) > null_tol) vt->row(i) /= (*s)(i);
    if ((*s)(i) > refine_tol) continue;
    // Small singular values: re-orthonormalise against the rows above, and
    // complete numerically null directions with canonical vectors.
    auto orthogonalise = [&](Eigen::RowVectorXd v) {
      for (int pass = 0; pass < 2; ++pass) {
        for (int k = 0; k < i; ++k) v -= v.dot(vt->row(k)) * vt->row(k);
      }
      return v;
    };
    Eigen::RowVectorXd v = orthogonalise(vt->row(i));
    if ((*s)(i) <= null_tol || v.norm() < 0.5) {
      double best = -1.0;
      for (int j = 0; j < f && best < 0.5; ++j) {
        Eigen::RowVectorXd e = Eigen::RowVectorXd::Zero(f);
        e(j) = 1.0;
        Eigen::RowVectorXd c = orthogonalise(e);
        if (c.norm() > best) {
          best = c.norm();
          v = c;
        }
      }
    }
    vt->row(i) = v / v.norm();
  }
}

// scikit-learn's svd_flip(u, v, u_based_decision=False): the largest
// absolute entry of each row of vt is made positive.
void FlipSigns(RowMatrixXd* vt) {
  for (Eigen::Index i = 0; i < vt->rows(); ++i) {
    Eigen::Index arg = 0;
    double best = -1.0;
    for (Eigen::Index j = 0; j < vt->cols(); ++j) {
      const double a = std::fabs((*vt)(i, j));
      if (a > best) {
        best = a;
        arg = j;
      }
    }
    if ((*vt)(i, arg) < 0.0) vt->row(i) *= -1.0;
  }
}

// A batch's shape and values, against the fitted feature count
// (n_features 0: not fitted yet, and then at least 2 samples).
void RequireBatch(const Eigen::Ref<const RowMatrixXd>& x, int n_features) {
  const int n = static_cast<int>(x.rows());
  const int f = static_cast<int>(x.cols());
  if (n < 1 || f < 1) {
    throw std::invalid_argument(
        "X: must have at least one sample and one "
        "feature, got " +
        std::to_string(n) + " x " + std::to_string(f));
  }
  if (n_features > 0 && f != n_features) {
    throw std::invalid_argument("X: has " + std::to_string(f) +
                                " features, but the PCA was fitted with " +
                                std::to_string(n_features));
  }
  RequireFiniteMatrix(x, "X");
  if (n_features == 0 && n < 2) {
    throw std::invalid_argument("X: the first batch needs at least 2 samples, got " +
                                std::to_string(n));
  }
}

// Number of components the basis keeps (scikit-learn's n_components_) after
// a batch of n samples of f features: the current basis's n_internal after
// the first batch, else the selection's; a count or fraction must fit in the
// features and the batch.
int KeptComponents(const PcaOptions& options, bool first, int n_internal, int n, int f) {
  int keep;
  if (!first) {
    keep = n_internal;
  } else if (options.n_components) {
    keep = *options.n_components;
  } else if (options.fraction) {
    keep = std::max(1, static_cast<int>(std::ceil(*options.fraction * f - 1e-9)));
  } else {
    keep = std::min(n, f);
  }
  if (options.n_components || options.fraction) {
    const char* field = options.n_components ? "n_components" : "fraction";
    if (keep > f) {
      throw std::invalid_argument(std::string(field) + ": " + std::to_string(keep) +
                                  " components exceed the " + std::to_string(f) + " features");
    }
    if (keep > n) {
      throw std::invalid_argument(std::string(field) + ": " + std::to_string(keep) +
                                  " components need batches of at least as many samples, got a "
                                  "batch of " +
                                  std::to_string(n));
    }
  }
  return keep;
}

// The state a batch is merged into: `seen` samples (0 before the first
// batch) with this per-feature mean and variance, and the basis (n_internal
// rows) scaled by its singular values.
struct FittedMoments {
  std::int64_t seen;
  int n_internal;
  const Eigen::VectorXd& mean;
  const Eigen::VectorXd& var;
  const Eigen::VectorXd& singular;
  const RowMatrixXd& basis;
};

// Per-feature mean and variance merged with the previous ones
// (scikit-learn's _incremental_mean_and_var), and the stacked matrix,
// built in place in a reused workspace: [diag(S) V ; X - mean_batch ;
// correction]. Returns the merged mean and variance (row vectors).
std::pair<Eigen::RowVectorXd, Eigen::RowVectorXd> StackBatch(const Eigen::Ref<const RowMatrixXd>& x,
                                                             const FittedMoments& fitted,
                                                             RowMatrixXd* stacked) {
  const int n = static_cast<int>(x.rows());
  const int f = static_cast<int>(x.cols());
  const bool first = fitted.seen == 0;
  const double last_n = static_cast<double>(fitted.seen);
  const double total_n = last_n + n;
  // Row by row: x is row-major, so column reductions would stride.
  Eigen::RowVectorXd new_sum = Eigen::RowVectorXd::Zero(f);
  for (int i = 0; i < n; ++i) new_sum += x.row(i);
  const Eigen::RowVectorXd batch_mean = new_sum / n;
  const int top = first ? 0 : fitted.n_internal;
  stacked->resize(top + n + (first ? 0 : 1), f);
  if (!first) stacked->topRows(top) = fitted.singular.asDiagonal() * fitted.basis;
  Eigen::ArrayXd correction = Eigen::ArrayXd::Zero(f);
  Eigen::ArrayXd squares = Eigen::ArrayXd::Zero(f);
  for (int i = 0; i < n; ++i) {
    auto row = stacked->row(top + i);
    row = x.row(i) - batch_mean;
    correction += row.array().transpose();
    squares += row.array().square().transpose();
  }
  const Eigen::RowVectorXd new_unnorm = (squares - correction.square() / n).matrix().transpose();
  Eigen::RowVectorXd updated_mean, updated_unnorm;
  if (first) {
    updated_mean = batch_mean;
    updated_unnorm = new_unnorm;
  } else {
    const Eigen::RowVectorXd last_sum = fitted.mean.transpose() * last_n;
    updated_mean = (last_sum + new_sum) / total_n;
    const double last_over_new = last_n / n;
    updated_unnorm =
        (fitted.var.transpose() * last_n + new_unnorm).array() +
        last_over_new / total_n * (last_sum / last_over_new - new_sum).array().square();
    stacked->bottomRows(1) =
        std::sqrt(last_n / total_n * n) * (fitted.mean.transpose() - batch_mean);
  }
  return {updated_mean, updated_unnorm / total_n};
}

}  // namespace

void IncrementalPCA::RequireFitted(const char* what) const {
  if (!fitted()) {
    throw NotFittedError(std::string("IncrementalPCA.") + what +
                         ": not fitted yet; call partial_fit or fit first");
  }
}

void IncrementalPCA::PartialFit(const Eigen::Ref<const RowMatrixXd>& x) {
  const bool first = !fitted();
  RequireBatch(x, first ? 0 : n_features_);
  const int n = static_cast<int>(x.rows());
  const int f = static_cast<int>(x.cols());
  const int keep = KeptComponents(options_, first, n_internal_, n, f);
  const auto [updated_mean, updated_var] = StackBatch(
      x, FittedMoments{n_samples_seen_, n_internal_, mean_, var_, singular_, basis_}, &stacked_);
  const double total_n = static_cast<double>(n_samples_seen_) + n;

  Eigen::VectorXd s;
  GramSvd(stacked_, keep, &gram_, &vt_, &s);
  FlipSigns(&vt_);

  const double total_variance = (updated_var.array() * total_n).sum();
  all_variance_ = s.array().square() / (total_n - 1.0);
  all_ratio_ = total_variance > 0.0 ? Eigen::VectorXd(s.array().square() / total_variance)
                                    : Eigen::VectorXd::Zero(s.size());
  n_features_ = f;
  n_internal_ = keep;
  n_samples_seen_ += n;
  std::swap(basis_, vt_);  // vt_ keeps the old buffer for the next update
  singular_ = s.head(keep);
  mean_ = updated_mean.transpose();
  var_ = updated_var.transpose();
  SelectComponents(n);
}

void IncrementalPCA::SelectComponents(int batch_samples) {
  if (!frozen_) {
    if (options_.variance) {
      double cumulative = 0.0;
      int k = 0;
      while (k < n_internal_) {
        cumulative += all_ratio_(k);
        ++k;
        if (cumulative >= *options_.variance - 1e-12) break;
      }
      n_components_ = std::max(1, k);
    } else {
      n_components_ = n_internal_;
    }
  }
  const int k = n_components_;
  const int total = static_cast<int>(all_variance_.size());
  if (options_.variance) {
    noise_variance_ = k < total ? all_variance_.tail(total - k).mean() : 0.0;
  } else if (k != batch_samples && k != n_features_ && k < total) {
    noise_variance_ = all_variance_.tail(total - k).mean();
  } else {
    noise_variance_ = 0.0;
  }
  components_f_ = basis_.topRows(k).cast<float>();
  mean_f_ = mean_.cast<float>();
}

void IncrementalPCA::Fit(const Eigen::Ref<const RowMatrixXd>& x, int batch_size) {
  const int n = static_cast<int>(x.rows());
  if (batch_size < 0) {
    throw std::invalid_argument("batch_size: must be >= 0, got " + std::to_string(batch_size));
  }
  const int size = batch_size > 0 ? batch_size : 5 * static_cast<int>(x.cols());
  const int min_batch = options_.n_components.value_or(0);
  // scikit-learn's gen_batches(n, size, min_batch_size=n_components).
  int start = 0;
  for (int b = 0; b < n / size; ++b) {
    const int end = start + size;
    if (end + min_batch > n) continue;
    PartialFit(x.middleRows(start, end - start));
    start = end;
  }
  if (start < n) PartialFit(x.middleRows(start, n - start));
}

RowMatrixXd IncrementalPCA::Transform(const Eigen::Ref<const RowMatrixXd>& x) const {
  RequireFitted("transform");
  if (x.cols() != n_features_) {
    throw std::invalid_argument("X: has " + std::to_string(x.cols()) +
                                " features, but the PCA was fitted with " +
                                std::to_string(n_features_));
  }
  RequireFiniteMatrix(x, "X");
  return (x.rowwise() - mean_.transpose()) * basis_.topRows(n_components_).transpose();
}

RowMatrixXd IncrementalPCA::InverseTransform(const Eigen::Ref<const RowMatrixXd>& z) const {
  RequireFitted("inverse_transform");
  if (z.cols() != n_components_) {
    throw std::invalid_argument("X: has " + std::to_string(z.cols()) +
                                " columns, but the PCA keeps " + std::to_string(n_components_) +
                                " components");
  }
  RequireFiniteMatrix(z, "X");
  RowMatrixXd out = z * basis_.topRows(n_components_);
  out.rowwise() += mean_.transpose();
  return out;
}

void IncrementalPCA::Freeze() {
  RequireFitted("freeze");
  frozen_ = true;
}

RowMatrixXd IncrementalPCA::components() const { return basis_.topRows(n_components_); }
Eigen::VectorXd IncrementalPCA::explained_variance() const {
  return all_variance_.head(n_components_);
}
Eigen::VectorXd IncrementalPCA::explained_variance_ratio() const {
  return all_ratio_.head(n_components_);
}
Eigen::VectorXd IncrementalPCA::singular_values() const { return singular_.head(n_components_); }

}  // namespace uavrelay
