// Internals shared by the bundle calibrations (not an API): parameter blocks of the model, the
// reprojection functors, the two data layouts (outside-in, inside-out) as parts that add
// themselves to one problem (alone, or both for the joint bundle), robust weighting and the
// covariance in Calibration's order.
#pragma once

#include <ceres/ceres.h>

#include <array>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "core/calibration/bundle.hpp"
#include "core/calibration/paper_method.hpp"
#include "core/calibration/pose_parameters.hpp"
#include "core/camera/intrinsics.hpp"

namespace omni::detail {

/// The model as Ceres parameter blocks: axis k packed [n, o] (AxisLineManifold), encoder k as
/// scale[1] and harmonics[4] = (b1, c1, b2, c2) (EncoderLinear).
struct ModelBlocks {
  double axis1[6], axis2[6];
  double scale1[1], harm1[4], scale2[1], harm2[4];

  explicit ModelBlocks(const TwoAxisModel& m);
  TwoAxisModel model() const;
  /// Blocks in Calibration's covariance order (tangent sizes 4, 4, 1, 4, 1, 4 = 18).
  std::vector<const double*> ordered() const {
    return {axis1, axis2, scale1, harm1, scale2, harm2};
  }
  /// The same, mutable: the first parameter blocks of every view's residual.
  std::vector<double*> ordered() { return {axis1, axis2, scale1, harm1, scale2, harm2}; }
};

/// ref_from_cam on any scalar from the model blocks, readings and a view correction.
template <typename T>
Rigid3<T> ref_from_cam_blocks(const T* a1, const T* a2, const T* s1, const T* h1, const T* s2,
                              const T* h2, double pan_reading, double tilt_reading, const T* corr) {
  const T pan_r = T(pan_reading) + corr[0];
  const T tilt_r = T(tilt_reading) + corr[1];
  const T q1[5] = {s1[0], h1[0], h1[1], h1[2], h1[3]};
  const T q2[5] = {s2[0], h2[0], h2[1], h2[2], h2[3]};
  const T pan = EncoderLinear::evaluate(pan_r, q1);
  const T tilt = EncoderLinear::evaluate(tilt_r, q2);
  return TwoAxisModel::ref_from_cam<T>(a1, a1 + 3, a2, a2 + 3, pan, tilt);
}

/// The pixel σ of one noise group (one camera in one data set), shared by its point sets
/// (estimated between solves).
struct Weighting {
  double inv_sigma = 10.0;  ///< 1 / σ_px
};

/// The prior σ of the per-view angle corrections (the encoders' repeatability), shared by every
/// correction of every data set (estimated between solves).
struct PriorWeighting {
  double inv_sigma_pan = 0, inv_sigma_tilt = 0;
};

/// One image of a point set: the residuals are w_k · (π(cam_from_X · X_k) − u_k) / σ.
struct PointSet {
  camera::Intrinsicsd intrinsics;       ///< the set's camera
  std::vector<Eigen::Vector3d> points;  ///< X_k in the set's own frame (board/target)
  std::vector<Eigen::Vector2d> pixels;  ///< u_k
  std::vector<double> weights;          ///< √(Huber weight) per point, 1 = inlier
  const Weighting* weighting = nullptr;
  int camera = 0;  ///< for per-camera statistics

  template <typename T>
  void residuals(const Rigid3<T>& cam_from_set, T* r) const {
    const camera::Intrinsics<T> cam = intrinsics.cast<T>();
    const T s = T(weighting->inv_sigma);
    for (size_t i = 0; i < points.size(); ++i) {
      const Vec3<T> p = cam_from_set * points[i].cast<T>();
      const Eigen::Matrix<T, 2, 1> uv = cam.project(p);
      const T w = T(weights[i]) * s;
      r[2 * i] = w * (uv.x() - pixels[i].x());
      r[2 * i + 1] = w * (uv.y() - pixels[i].y());
    }
  }
};

/// A view's stage readings: the transforms below start their blocks with the model's six and the
/// view's correction, which give ref_from_cam at these readings.
struct ViewReadings {
  double pan_reading, tilt_reading;
  template <typename T>
  Rigid3<T> ref_from_cam(T const* const* p) const {
    return ref_from_cam_blocks(p[0], p[1], p[2], p[3], p[4], p[5], pan_reading, tilt_reading, p[6]);
  }
};

/// Outside-in: aux camera c sees the board at view (step) i. Blocks: a1, a2, s1, h1, s2, h2,
/// correction, cam_from_ref, ref_from_board (36 values).
struct OutsideViewTransform : ViewReadings {
  static constexpr int kNumValues = 36;
  template <typename T>
  Rigid3<T> operator()(T const* const* p) const {
    return pose_transform(p[7]) * ref_from_cam(p) * pose_transform(p[8]);
  }
};

/// Inside-out: the main camera sees static target j at view i. Blocks: a1, a2, s1, h1, s2, h2,
/// correction, ref_from_target (32 values).
struct InsideViewTransform : ViewReadings {
  static constexpr int kNumValues = 32;
  template <typename T>
  Rigid3<T> operator()(T const* const* p) const {
    return ref_from_cam(p).inverse() * pose_transform(p[7]);
  }
};

/// Reprojection residuals of one point set whose camera-from-set transform is `F` of the
/// parameter blocks. The transform's derivative is taken once per view with Jets (forward mode);
/// each point's Jacobian follows by the chain rule in doubles (the camera model's analytic
/// ∂pixel/∂p), which is what makes 720 views × 49 points fast. Equal to autodiff of the
/// whole residual (tested in bundle_test.cpp).
template <class F>
class SetCost final : public ceres::CostFunction {
 public:
  static constexpr int N = F::kNumValues;
  SetCost(F f, const PointSet* set, const std::vector<int>& block_sizes) : f_(f), set_(set) {
    set_num_residuals(static_cast<int>(2 * set->points.size()));
    *mutable_parameter_block_sizes() = block_sizes;
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const PointSet& s = *set_;
    if (jacobians == nullptr) {
      s.residuals<double>(f_(parameters), residuals);
      return true;
    }
    using J = ceres::Jet<double, N>;
    const std::vector<int>& sizes = parameter_block_sizes();
    std::array<J, N> buf;
    std::array<const J*, 16> ptr{};
    int o = 0;
    for (size_t b = 0; b < sizes.size(); ++b) {
      ptr[b] = &buf[o];
      for (int i = 0; i < sizes[b]; ++i, ++o) buf[o] = J(parameters[b][i], o);
    }
    const Rigid3<J> t = f_(ptr.data());
    Eigen::Matrix3d r0;
    Eigen::Vector3d t0;
    Eigen::Matrix<double, 12, N> d;  // rows: R column-major (9), then t (3)
    for (int c = 0; c < 3; ++c) {
      for (int r = 0; r < 3; ++r) {
        r0(r, c) = t.linear()(r, c).a;
        d.row(3 * c + r) = t.linear()(r, c).v.transpose();
      }
      t0[c] = t.translation()[c].a;
      d.row(9 + c) = t.translation()[c].v.transpose();
    }
    const double inv_sigma = s.weighting->inv_sigma;
    Eigen::Matrix<double, 3, N> dp;
    Eigen::Matrix<double, 2, N> jr;
    for (size_t i = 0; i < s.points.size(); ++i) {
      const Eigen::Vector3d& x_s = s.points[i];
      const Eigen::Vector3d p = r0 * x_s + t0;
      dp = x_s.x() * d.template middleRows<3>(0) + x_s.y() * d.template middleRows<3>(3) +
           x_s.z() * d.template middleRows<3>(6) + d.template middleRows<3>(9);
      Eigen::Matrix<double, 2, 3> duv_dp;
      const Eigen::Vector2d uv = s.intrinsics.project(p, &duv_dp);
      const double w = s.weights[i] * inv_sigma;
      residuals[2 * i] = w * (uv.x() - s.pixels[i].x());
      residuals[2 * i + 1] = w * (uv.y() - s.pixels[i].y());
      jr.noalias() = (w * duv_dp) * dp;
      int off = 0;
      for (size_t b = 0; b < sizes.size(); ++b) {
        if (jacobians[b]) {
          for (int rr = 0; rr < 2; ++rr) {
            double* row = jacobians[b] + (2 * i + rr) * sizes[b];
            for (int c = 0; c < sizes[b]; ++c) row[c] = jr(rr, off + c);
          }
        }
        off += sizes[b];
      }
    }
    return true;
  }

 private:
  F f_;
  const PointSet* set_;
};

/// A fixed camera sees a fixed target: π(cam_from_ref · ref_from_target · X) (cam_from_ref may be
/// null: the main camera at zero readings, which is R).
struct StaticViewCost {
  const PointSet* set;
  template <typename T>
  bool operator()(const T* cam_from_ref, const T* ref_from_target, T* r) const {
    set->residuals<T>(pose_transform(cam_from_ref) * pose_transform(ref_from_target), r);
    return true;
  }
};
struct MainStaticViewCost {
  const PointSet* set;
  template <typename T>
  bool operator()(const T* ref_from_target, T* r) const {
    set->residuals<T>(pose_transform(ref_from_target), r);
    return true;
  }
};

/// Prior on a view correction: r = δ / σ (Gaussian: a robust prior would let a group of views
/// drift together by a common correction that their target's pose absorbs).
struct CorrectionPrior {
  const PriorWeighting* w;
  template <typename T>
  bool operator()(const T* corr, T* r) const {
    r[0] = corr[0] * T(w->inv_sigma_pan);
    r[1] = corr[1] * T(w->inv_sigma_tilt);
    return true;
  }
};

/// Prior on an encoder's harmonic coefficients (b1, c1, b2, c2): r = p / σ (BundleOptions::
/// harmonic_bound_rad), for an axis whose data cannot see them.
struct HarmonicPrior {
  double inv_sigma = 0;
  template <typename T>
  bool operator()(const T* harm, T* r) const {
    for (int i = 0; i < 4; ++i) r[i] = harm[i] * T(inv_sigma);
    return true;
  }
};

/// A residual block of pixel residuals with the set it came from and how to evaluate its raw
/// pixel errors at the current parameters.
struct PixelBlock {
  PointSet* set;
  ceres::CostFunction* cost;  ///< owned by the problem
  std::vector<double*> params;
  int prior = -1;  ///< index into BundleProblem::priors of its view correction (-1: none)
};

/// A correction's prior residual block.
struct PriorBlock {
  ceres::CostFunction* cost = nullptr;  ///< owned by the problem
  double* correction = nullptr;
  std::array<bool, 2> inlier{true, true};  ///< |δ| within 3σ (the trimmed noise estimate)
  int data_set = 0;
  std::string name;  ///< the view or step, for messages ("frame 000007_main.pgm", "step 12")
  /// Its points' RMS error is beyond QualityLimits::inconsistent_view_sigmas: the view is not what
  /// its readings predict (its points are outliers; the quality gate counts and names it).
  bool inconsistent = false;
};

/// One data set (a layout added to the problem) and the pixel σ of its points fitted view by
/// view (a free pose per view, no stage model): the quality gates' yardstick.
struct DataSet {
  std::string name;
  double view_sigma_px = 0;
};

/// One data set's angle corrections (δpan, δtilt): a range of BundleProblem::corrections.
struct CorrectionSpan {
  std::array<double, 2>* first = nullptr;
  size_t count = 0;
  std::array<double, 2>& operator[](size_t i) const { return first[i]; }
  size_t size() const { return count; }
  std::array<double, 2>* begin() const { return first; }
  std::array<double, 2>* end() const { return first + count; }
};

/// A bundle problem under construction: the model blocks every data set added to it shares,
/// and per data set its own pixel σ (a Weighting group), point sets and pixel blocks. The data
/// layouts below add themselves to one (outside-in, inside-out, or both for the joint bundle).
/// Not movable: Ceres holds pointers into it.
struct BundleProblem {
  explicit BundleProblem(const TwoAxisModel& start);
  /// Started from `start` over the readings `range` of every data set to be added, with the
  /// model's blocks added (add_model_blocks).
  BundleProblem(const TwoAxisModel& start, const ReadingRange& range, const BundleOptions& options);
  BundleProblem(const BundleProblem&) = delete;
  BundleProblem& operator=(const BundleProblem&) = delete;

  ceres::Problem problem;
  ModelBlocks model;
  ReadingRange range;  ///< readings of every data set added (set before add_model_blocks)
  std::array<bool, Calibration::kNumParameters> estimated{};  ///< filled by add_model_blocks
  std::vector<DataSet> data_sets;
  std::deque<Weighting> weightings;      ///< one per noise group (camera × data set)
  std::vector<double> initial_sigma_px;  ///< per weighting
  std::vector<std::string> set_names;    ///< per weighting ("inside-out main", ...)
  std::vector<int> weighting_data_set;   ///< per weighting: index into data_sets
  PriorWeighting prior;
  std::deque<PointSet> sets;
  std::vector<PixelBlock> blocks;
  std::deque<PriorBlock> priors;
  std::map<const double*, int> prior_of;  ///< correction block -> index into priors
  /// Harmonic blocks estimated under HarmonicPrior, with the prior's 1/σ (add_model_blocks).
  std::vector<std::pair<const double*, double>> harmonic_priors;
  /// Every data set's angle corrections in one array, in the order they were added, so that
  /// their addresses follow that order (Ceres orders an elimination group by address; see
  /// solver_options). Reserved before the first add_corrections, never reallocated after.
  std::vector<std::array<double, 2>> corrections;
  std::vector<double*> eliminate;  ///< the corrections Ceres eliminates (its Schur group 0)
  /// Names of the nuisance pose blocks and the frame their translation is in, for naming a weak
  /// direction ("static target 3", "R").
  std::vector<std::tuple<const double*, std::string, std::string>> pose_names;
  int num_cameras = 0;    ///< cameras of per_camera_rms_px
  std::string unsettled;  ///< solve_robust: why the iteration did not settle ("" if it did)

  /// Adds the model's blocks with manifolds and constness from `options` and `range`.
  void add_model_blocks(const BundleOptions& options);
  /// A new data set; returns its index.
  int add_data_set(const std::string& name, double view_sigma_px);
  /// A new pixel-σ group of data set `data_set`, started from `initial_sigma_px` when estimated.
  Weighting* add_weighting(const std::string& name, int data_set, double initial_sigma_px);
  /// A point set observed by `camera` (-1: not in the per-camera statistics).
  PointSet* add_set(const camera::Intrinsicsd& cam, std::vector<Eigen::Vector3d> points,
                    std::vector<Eigen::Vector2d> pixels, const Weighting* weighting, int camera);
  /// Adds a residual block of a point set; `correction` is the view's angle correction (or null).
  void add_pixel_block(PointSet* set, ceres::CostFunction* cost, std::vector<double*> params);
  /// Room for `n` corrections in all: the joint bundle's two data sets reserve their sum before
  /// the first is added (a single data set reserves its own in add_corrections).
  void reserve_corrections(size_t n);
  /// Adds `n` corrections (δpan, δtilt) of data set `data_set`, started at zero, each a block
  /// with the repeatability prior (or constant when a repeatability is 0); `names[i]` names
  /// correction i in messages. InvalidArgument beyond the room reserved.
  CorrectionSpan add_corrections(size_t n, const BundleOptions& options, int data_set,
                                 const std::vector<std::string>& names);
  /// Names a nuisance pose block (translation in frame `frame`).
  void name_pose(const double* block, const std::string& name, const std::string& frame);
};

/// Refuses too few views or too small reading ranges (CalibrationError with the reason).
void check_observable_ranges(const std::string& what, int views, double pan_range_rad,
                             double tilt_range_rad, const BundleOptions& options);

// --- outside-in layout --------------------------------------------------------------------

/// The outside-in nuisance parameters: aux extrinsics, board mount, link target, and one angle
/// correction per stage step (ordered by step id).
struct OutsideInBlocks {
  std::vector<std::array<double, 6>> cam_from_ref;
  std::array<double, 6> ref_from_board{}, ref_from_link{};
  CorrectionSpan corrections;
};

/// The outside-in start: the paper method on the same data and the pixel σ to start from.
struct OutsideInStart {
  Calibration paper;
  PaperDiagnostics diag;
  double sigma0_px = 0;
};

/// Readings of outside-in data; `steps` (may be null) receives the number of stage steps.
ReadingRange outside_in_range(const OutsideInData& data, int* steps);
OutsideInStart outside_in_start(const OutsideInData& data, const BundleOptions& options);
/// Adds the outside-in data's residuals to `bp` (aux camera c is camera `first_camera + c` in
/// the statistics). Nuisance parameters start from `start` and bp's current model, which must be
/// `start.paper.model` or near it (the aux extrinsics are the paper method's, in its R).
void add_outside_in(BundleProblem* bp, const OutsideInData& data, const OutsideInStart& start,
                    const BundleOptions& options, int first_camera, OutsideInBlocks* nb);
/// The report's outside-in poses (aux extrinsics, board mount) from the solved blocks.
void report_poses(const OutsideInBlocks& nb, BundleReport* report);

// --- inside-out layout --------------------------------------------------------------------

/// The inside-out nuisance parameters: static target poses and one angle correction per frame.
struct InsideOutBlocks {
  std::vector<std::array<double, 6>> ref_from_target;
  CorrectionSpan corrections;
};

/// The frames of inside-out data: the views of one image (TargetView::frame) saw the stage at
/// one position, so they share one reading and one angle correction; a view without a frame
/// name is a frame by itself. InvalidArgument if views of one frame differ in their readings.
struct InsideOutFrames {
  std::vector<size_t> of_view;     ///< per view, its frame's index
  std::vector<std::string> names;  ///< per frame ("frame NAME" or "view N")
};
InsideOutFrames inside_out_frames(const InsideOutData& data);

/// Per-view PnP of inside-out data: the target poses' start and the pixel σ to start from, and
/// the data's frames (validated before the PnP).
struct InsideOutStart {
  InsideOutFrames frames;
  std::vector<Rigid3d> cam_from_target;                   ///< per view
  std::vector<std::vector<Eigen::Vector3d>> view_points;  ///< per view, the points seen
  double sigma0_px = 0;
};

/// Validates inside-out data (InvalidArgument naming the view) and returns its readings.
ReadingRange inside_out_range(const InsideOutData& data);
InsideOutStart inside_out_start(const InsideOutData& data);
/// Adds the inside-out data's residuals to `bp` (the main camera is camera `camera` in the
/// statistics); the target poses start from bp's current model and `start`'s first view of each.
void add_inside_out(BundleProblem* bp, const InsideOutData& data, const InsideOutStart& start,
                    const BundleOptions& options, int camera, InsideOutBlocks* nb);
/// The report's inside-out poses (static targets) from the solved blocks.
void report_poses(const InsideOutBlocks& nb, BundleReport* report);

// --- solving ------------------------------------------------------------------------------

/// The solver's options for `bp`: one thread, and with corrections to eliminate a Schur ordering
/// that follows the residuals, not the heap's addresses (bit-identical runs).
ceres::Solver::Options solver_options(BundleProblem* bp, const BundleOptions& options);

/// One Ceres solve; CalibrationError when the solver fails or its cost is not finite.
ceres::Solver::Summary solve_once(BundleProblem* bp, const ceres::Solver::Options& so);

/// Solves, alternating with Huber reweighting (3σ) and the variance component estimation of
/// every pixel σ and repeatability not given (normal_equations.hpp), until both settle. Fills
/// out->residuals (pixel_sigma_px: the groups' σ pooled by their point counts), out->noise,
/// out->quality.data_sets and the report; a run that does not settle sets bp->unsettled.
void solve_robust(BundleProblem* bp, const BundleOptions& options, Calibration* out,
                  BundleReport* report);

struct NormalSummary;  // normal_equations.hpp

/// The 18×18 covariance of the model blocks (tangent space, Calibration's order) from the normal
/// equations' S⁻¹ (normal_equations.hpp; blocks held constant: zero); refuses a
/// singular normal matrix (CalibrationError naming `weakest`, the weakest direction in words).
Calibration::Covariance model_covariance(const NormalSummary& ns, const ModelBlocks& b,
                                         const std::string& weakest, BundleReport* report);

/// The quality gates (calibration_quality.cpp): fills cal->quality from its covariance, valid
/// range and data-set fits (already in cal->quality.data_sets), the weakest direction, the
/// restart shift (< 0: not checked) and `unsettled` (non-empty: the iteration did not settle).
void assess_quality(Calibration* cal, double sigma_inflation, const std::string& weakest,
                    double restart_shift_sigma, const std::string& unsettled,
                    const QualityLimits& limits);

/// The parts of a bundle's result every layout shares: model, estimated flags, the estimated
/// repeatabilities, the valid range, provenance (`method`), the report's angle corrections
/// (bp->corrections, in the order the data sets were added); then (with compute_covariance)
/// the covariance and the quality gates, throwing CalibrationError with the reasons when one
/// fails (unless options.keep_failed).
void finish_calibration(BundleProblem* bp, const BundleOptions& options, const char* method,
                        Calibration* out, BundleReport* report);

/// solve_robust, then finish_calibration: the calibration of a problem every data set was added
/// to.
Calibration solve_bundle(BundleProblem* bp, const BundleOptions& options, const char* method,
                         BundleReport* report);

/// A bundle of one layout alone: `add(&bp, &nb)` adds the layout's residuals to a problem started
/// from `start` over `range`; then solve_bundle (`method`) and the layout's poses in the report.
template <class Blocks, class Add>
Calibration solve_layout(const TwoAxisModel& start, const ReadingRange& range,
                         const BundleOptions& options, const char* method, BundleReport* report,
                         const Add& add) {
  BundleProblem bp(start, range, options);
  Blocks nb;
  add(&bp, &nb);
  Calibration out = solve_bundle(&bp, options, method, report);
  report_poses(nb, report);
  return out;
}

}  // namespace omni::detail
