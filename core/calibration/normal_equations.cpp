#include "core/calibration/normal_equations.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <thread>

#include "core/geometry/axis_line_basis.hpp"

namespace omni::detail {
namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A vector in R in words: the nearest of R's axes when within ~25°, else its components.
std::string direction_words(const Eigen::Vector3d& v) {
  static const char* names[3][2] = {{"R's +x (right)", "R's -x (left)"},
                                    {"R's +y (down)", "R's -y (up)"},
                                    {"R's +z (forward)", "R's -z (back)"}};
  Eigen::Index k = 0;
  v.cwiseAbs().maxCoeff(&k);
  if (std::abs(v[k]) >= 0.9 * v.norm()) return names[k][v[k] > 0 ? 0 : 1];
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f, %.2f) in R", v.x(), v.y(), v.z());
  return buf;
}

// Where each non-constant parameter block's tangent columns are.
struct Columns {
  std::map<const double*, int> rest_offset;  // block -> first column of S
  std::map<const double*, int> correction;   // block -> correction index
  std::vector<std::string> labels;
  int n = 0;
};

void add_model_labels(const BundleProblem& bp, Columns* c) {
  const ceres::Problem& p = bp.problem;
  const ModelBlocks& m = bp.model;
  const TwoAxisModel model = m.model();
  const char* enc[2] = {"pan", "tilt"};
  const std::vector<const double*> blocks = m.ordered();
  for (size_t b = 0; b < blocks.size(); ++b) {
    const double* blk = blocks[b];
    if (p.IsParameterBlockConstant(blk)) continue;
    c->rest_offset[blk] = c->n;
    if (b < 2) {
      Eigen::Vector3d b1, b2;
      axis_tangent_basis((b == 0 ? model.axis1 : model.axis2).direction, &b1, &b2);
      const std::string axis = "axis " + std::to_string(b + 1);
      c->labels.push_back(axis + " direction turning about " + direction_words(b1));
      c->labels.push_back(axis + " direction turning about " + direction_words(b2));
      c->labels.push_back(axis + " position along " + direction_words(b1));
      c->labels.push_back(axis + " position along " + direction_words(b2));
    } else if (b == 2 || b == 4) {
      c->labels.push_back(std::string(enc[b == 2 ? 0 : 1]) + " encoder scale");
    } else {
      const std::string e = std::string(enc[b == 3 ? 0 : 1]) + " encoder ";
      c->labels.push_back(e + "1st harmonic (sine)");
      c->labels.push_back(e + "1st harmonic (cosine)");
      c->labels.push_back(e + "2nd harmonic (sine)");
      c->labels.push_back(e + "2nd harmonic (cosine)");
    }
    c->n += p.ParameterBlockTangentSize(blk);
  }
}

Columns make_columns(const BundleProblem& bp) {
  Columns c;
  add_model_labels(bp, &c);
  for (size_t i = 0; i < bp.eliminate.size(); ++i)
    c.correction[bp.eliminate[i]] = static_cast<int>(i);
  std::map<const double*, std::pair<std::string, std::string>> names;
  for (const auto& [blk, name, frame] : bp.pose_names) names[blk] = {name, frame};
  for (const PixelBlock& pb : bp.blocks) {
    for (double* blk : pb.params) {
      if (c.rest_offset.count(blk) || c.correction.count(blk)) continue;
      if (bp.problem.IsParameterBlockConstant(blk)) continue;
      c.rest_offset[blk] = c.n;
      const int size = bp.problem.ParameterBlockTangentSize(blk);
      const auto it = names.find(blk);
      const std::string name = it != names.end() ? it->second.first : "a nuisance pose";
      const std::string frame = it != names.end() ? it->second.second : "its frame";
      static const char* xyz = "xyz";
      for (int k = 0; k < size; ++k) {
        if (size == kPoseParameters) {
          c.labels.push_back(k < 3 ? name + " rotation about " + frame + "'s " + xyz[k]
                                   : name + " translation along " + frame + "'s " + xyz[k - 3]);
        } else {
          c.labels.push_back(name + " parameter " + std::to_string(k));
        }
      }
      c.n += size;
    }
  }
  return c;
}

// One residual block's contribution to the normal equations.
struct BlockNormal {
  int correction = -1;
  int weighting = -1;                           // pixel blocks: their group; prior blocks: -1
  Eigen::Matrix2d a = Eigen::Matrix2d::Zero();  // Σ aaᵀ
  RowMatrix b;                                  // Σ a bᵀ (2 × k, local columns)
  RowMatrix c;                                  // Σ bbᵀ (k × k)
  std::vector<int> cols;                        // local column -> column of S
  double sq = 0;
  double rows = 0;
  double sq_in = 0;  // rows of inlier points (pixel blocks)
  double rows_in = 0;
};

// Evaluates a residual block with tangent-space Jacobians and accumulates its normal blocks.
void evaluate_block(const ceres::Problem& problem, const Columns& cols, ceres::CostFunction* cost,
                    const std::vector<double*>& params, const std::vector<double>* point_weights,
                    BlockNormal* out) {
  const int m = cost->num_residuals();
  const std::vector<int32_t>& sizes = cost->parameter_block_sizes();
  std::vector<double> r(m);
  std::vector<std::vector<double>> jac(params.size());
  std::vector<double*> jptr(params.size());
  for (size_t b = 0; b < params.size(); ++b) {
    jac[b].resize(static_cast<size_t>(m) * sizes[b]);
    jptr[b] = jac[b].data();
  }
  cost->Evaluate(params.data(), r.data(), jptr.data());
  out->rows = m;
  for (double v : r) out->sq += v * v;
  if (point_weights) {
    for (size_t k = 0; k < point_weights->size(); ++k) {
      if ((*point_weights)[k] < 1.0) continue;
      out->sq_in += r[2 * k] * r[2 * k] + r[2 * k + 1] * r[2 * k + 1];
      out->rows_in += 2;
    }
  }
  // Tangent Jacobians of the correction (a: m × 2) and of the other blocks (m × k).
  Eigen::MatrixXd ja = Eigen::MatrixXd::Zero(m, 2);
  std::vector<Eigen::MatrixXd> parts;
  for (size_t b = 0; b < params.size(); ++b) {
    const double* blk = params[b];
    if (problem.IsParameterBlockConstant(blk)) continue;
    const Eigen::Map<const RowMatrix> amb(jac[b].data(), m, sizes[b]);
    Eigen::MatrixXd tan;
    if (const ceres::Manifold* man = problem.GetManifold(blk)) {
      RowMatrix plus(man->AmbientSize(), man->TangentSize());
      man->PlusJacobian(blk, plus.data());
      tan = amb * plus;
    } else {
      tan = amb;
    }
    const auto corr = cols.correction.find(blk);
    if (corr != cols.correction.end()) {
      out->correction = corr->second;
      ja = tan;
      continue;
    }
    const int first = cols.rest_offset.at(blk);
    for (int k = 0; k < tan.cols(); ++k) out->cols.push_back(first + k);
    parts.push_back(std::move(tan));
  }
  Eigen::MatrixXd jb(m, static_cast<Eigen::Index>(out->cols.size()));
  Eigen::Index at = 0;
  for (const Eigen::MatrixXd& p : parts) {
    jb.middleCols(at, p.cols()) = p;
    at += p.cols();
  }
  out->a = ja.transpose() * ja;
  out->b = ja.transpose() * jb;
  out->c = jb.transpose() * jb;
}

}  // namespace

NormalSummary summarise_normal_equations(const BundleProblem& bp, int threads) {
  const Columns cols = make_columns(bp);
  NormalSummary s;
  s.labels = cols.labels;
  const size_t n_groups = bp.weightings.size();
  std::map<const Weighting*, int> group_of;
  for (size_t g = 0; g < n_groups; ++g) group_of[&bp.weightings[g]] = static_cast<int>(g);

  // Every block evaluated into its own slot; slices of blocks per thread.
  const size_t n_pixel = bp.blocks.size();
  std::vector<BlockNormal> blocks(n_pixel + bp.priors.size());
  auto work = [&](size_t lo, size_t hi) {
    for (size_t i = lo; i < hi; ++i) {
      if (i < n_pixel) {
        const PixelBlock& pb = bp.blocks[i];
        evaluate_block(bp.problem, cols, pb.cost, pb.params, &pb.set->weights, &blocks[i]);
        blocks[i].weighting = group_of.at(pb.set->weighting);
      } else {
        const PriorBlock& pr = bp.priors[i - n_pixel];
        evaluate_block(bp.problem, cols, pr.cost, {pr.correction}, nullptr, &blocks[i]);
      }
    }
  };
  const size_t n = blocks.size();
  const size_t t = std::max<size_t>(1, std::min<size_t>(static_cast<size_t>(threads), n));
  std::vector<std::thread> pool;
  for (size_t k = 1; k < t; ++k) pool.emplace_back(work, n * k / t, n * (k + 1) / t);
  work(0, n / t);
  for (std::thread& th : pool) th.join();

  // Sums in block order.
  const int nr = cols.n;
  const size_t nc = bp.eliminate.size();
  std::vector<Eigen::Matrix2d> e(nc, Eigen::Matrix2d::Zero());
  std::vector<RowMatrix> f(nc, RowMatrix::Zero(2, nr));
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(nr, nr);
  std::vector<Eigen::MatrixXd> cg(n_groups, Eigen::MatrixXd::Zero(nr, nr));
  s.pixel_sq.assign(n_groups, 0.0);
  s.pixel_rows.assign(n_groups, 0.0);
  s.pixel_trace.assign(n_groups, 0.0);
  s.pixel_sq_in.assign(n_groups, 0.0);
  s.pixel_rows_in.assign(n_groups, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const BlockNormal& bn = blocks[i];
    const size_t k = bn.cols.size();
    for (size_t x = 0; x < k; ++x) {
      for (size_t y = 0; y < k; ++y) {
        g(bn.cols[x], bn.cols[y]) += bn.c(x, y);
        if (bn.weighting >= 0) cg[bn.weighting](bn.cols[x], bn.cols[y]) += bn.c(x, y);
      }
    }
    if (bn.correction >= 0) {
      e[bn.correction] += bn.a;
      for (size_t x = 0; x < k; ++x) f[bn.correction].col(bn.cols[x]) += bn.b.col(x);
    }
    if (bn.weighting >= 0) {
      s.pixel_sq[bn.weighting] += bn.sq;
      s.pixel_rows[bn.weighting] += bn.rows;
      s.pixel_sq_in[bn.weighting] += bn.sq_in;
      s.pixel_rows_in[bn.weighting] += bn.rows_in;
    } else {
      // A prior block: row 0 is pan, row 1 tilt; its Jacobian is diagonal.
      const PriorBlock& pr = bp.priors[i - n_pixel];
      const double inv[2] = {bp.prior.inv_sigma_pan, bp.prior.inv_sigma_tilt};
      for (int a = 0; a < 2; ++a) {
        const double r2 = pr.correction[a] * inv[a] * pr.correction[a] * inv[a];
        s.prior_sq[a] += r2;
        s.prior_rows[a] += 1;
        if (pr.inlier[a]) {
          s.prior_sq_in[a] += r2;
          s.prior_rows_in[a] += 1;
        }
      }
    }
  }
  // The harmonic priors (identity Jacobians scaled by 1/σ): their columns' diagonal.
  for (const auto& [blk, inv_sigma] : bp.harmonic_priors) {
    const int first = cols.rest_offset.at(blk);
    for (int i = 0; i < 4; ++i) g(first + i, first + i) += inv_sigma * inv_sigma;
  }
  Eigen::MatrixXd reduced = g;
  std::vector<Eigen::Matrix2d> e_inv(nc);
  std::vector<RowMatrix> kf(nc);
  for (size_t i = 0; i < nc; ++i) {
    e_inv[i] = e[i].inverse();
    kf[i] = e_inv[i] * f[i];
    reduced.noalias() -= f[i].transpose() * kf[i];
  }
  reduced = 0.5 * (reduced + reduced.transpose());
  s.reduced = reduced;
  const Eigen::LLT<Eigen::MatrixXd> llt(reduced);
  if (llt.info() != Eigen::Success || !reduced.allFinite()) return s;
  const Eigen::MatrixXd s_inv = llt.solve(Eigen::MatrixXd::Identity(nr, nr));
  if (!s_inv.allFinite()) return s;
  s.positive_definite = true;
  s.reduced_inverse = s_inv;
  s.column_of = cols.rest_offset;
  std::vector<Eigen::Matrix2d> p_ii(nc);
  std::vector<RowMatrix> p_ix(nc);
  for (size_t i = 0; i < nc; ++i) {
    p_ix[i] = -kf[i] * s_inv;
    p_ii[i] = e_inv[i] - p_ix[i] * kf[i].transpose();
  }
  for (size_t i = 0; i < n; ++i) {
    const BlockNormal& bn = blocks[i];
    if (bn.correction < 0) continue;
    const int c = bn.correction;
    if (bn.weighting >= 0) {
      double t2 = (p_ii[c].cwiseProduct(bn.a)).sum();
      for (size_t x = 0; x < bn.cols.size(); ++x) {
        t2 += 2.0 * p_ix[c].col(bn.cols[x]).dot(bn.b.col(x));
      }
      s.pixel_trace[bn.weighting] += t2;
    } else {
      const double inv[2] = {bp.prior.inv_sigma_pan, bp.prior.inv_sigma_tilt};
      for (int a = 0; a < 2; ++a) s.prior_trace[a] += p_ii[c](a, a) * inv[a] * inv[a];
    }
  }
  for (size_t gi = 0; gi < n_groups; ++gi) s.pixel_trace[gi] += s_inv.cwiseProduct(cg[gi]).sum();
  return s;
}

WeakDirection weakest_direction(const NormalSummary& s) {
  WeakDirection w;
  const Eigen::Index n = s.reduced.rows();
  if (n == 0) return w;
  Eigen::VectorXd d = s.reduced.diagonal();
  for (Eigen::Index i = 0; i < n; ++i) d[i] = d[i] > 0 ? 1.0 / std::sqrt(d[i]) : 0.0;
  const Eigen::MatrixXd scaled = d.asDiagonal() * s.reduced * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  if (eig.info() != Eigen::Success) {
    w.sigma_inflation = std::numeric_limits<double>::infinity();
    w.words = "the normal matrix could not be decomposed";
    return w;
  }
  const double lmin = eig.eigenvalues()[0];
  w.sigma_inflation = lmin > 0 ? 1.0 / std::sqrt(lmin) : std::numeric_limits<double>::infinity();
  const Eigen::VectorXd v = eig.eigenvectors().col(0);
  std::vector<Eigen::Index> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](Eigen::Index a, Eigen::Index b) { return std::abs(v[a]) > std::abs(v[b]); });
  const double top = std::abs(v[order[0]]);
  const double sign0 = v[order[0]] > 0 ? 1.0 : -1.0;
  std::string words;
  for (size_t k = 0; k < order.size() && k < 4; ++k) {
    const double c = v[order[k]] * sign0;
    if (std::abs(c) < 0.3 * top) break;
    char share[32];
    std::snprintf(share, sizeof share, " (%+.2f)", c);
    words += (k == 0 ? "" : (c > 0 ? " with " : " against ")) + s.labels[order[k]] + share;
  }
  w.words = words;
  return w;
}

}  // namespace omni::detail
