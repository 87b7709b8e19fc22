#include "core/calibration/sequence_calibration.hpp"

#include <algorithm>
#include <filesystem>
#include <future>
#include <map>
#include <set>

#include "core/calibration/target_association.hpp"
#include "core/common/error.hpp"
#include "core/io/sequence.hpp"
#include "core/vision/board_file.hpp"
#include "core/vision/checkerboard_detect.hpp"
#include "core/vision/dot_detector.hpp"
#include "core/vision/image_file.hpp"
#include "core/vision/target_file.hpp"
#include "core/vision/visp_camera.hpp"

namespace omni {
namespace {

struct Loaded {
  io::Sequence seq;
  std::map<std::string, camera::Camera> cameras;
  DotTarget target;
};

Loaded load(const std::string& dir) {
  Loaded l;
  l.seq = io::read_sequence(dir);
  for (const auto& [name, file] : l.seq.info.cameras) {
    l.cameras[name] = vision::load_camera_xml(l.seq.path_of(file));
  }
  if (!l.seq.info.target.empty()) l.target = vision::load_target(l.seq.path_of(l.seq.info.target));
  return l;
}

// "aux1" -> 0, "aux2" -> 1, ...; -1 for other names.
int aux_index(const std::string& name) {
  if (name.rfind("aux", 0) != 0 || name.size() < 4) return -1;
  try {
    return std::stoi(name.substr(3)) - 1;
  } catch (...) {
    return -1;
  }
}

void skip(SequenceCalibrationReport* r, const io::SequenceFrame& f, const std::string& why) {
  if (r) r->skipped.push_back(f.image + ": " + why);
}

// Runs `detect` on the frames two at a time (each frame is independent) and hands each result to
// `use` in the frames' order, then reports progress.
template <class Detect, class Use>
void detect_in_pairs(const std::vector<const io::SequenceFrame*>& frames, const Detect& detect,
                     const Use& use, const std::function<void(size_t, size_t)>& progress) {
  using Detected = decltype(detect(*frames.front()));
  for (size_t b = 0; b < frames.size(); b += 2) {
    std::future<Detected> second;
    if (b + 1 < frames.size()) second = std::async(std::launch::async, detect, *frames[b + 1]);
    std::vector<Detected> got{detect(*frames[b])};
    if (second.valid()) got.push_back(second.get());
    for (size_t i = 0; i < got.size(); ++i) {
      use(*frames[b + i], got[i]);
      if (progress) progress(b + i + 1, frames.size());
    }
  }
}

}  // namespace

Checkerboard sequence_board(const std::string& dir) {
  const io::Sequence seq = io::read_sequence(dir);
  const nlohmann::json& prov = seq.info.provenance;
  const std::string manifest = seq.path_of(io::kManifestName);
  if (!prov.is_object() || !prov.contains("rig_file") || !prov["rig_file"].is_string() ||
      prov["rig_file"].get<std::string>().empty()) {
    throw FormatError(manifest, "provenance.rig_file",
                      "the sequence names no rig file, so its calibration board is unknown");
  }
  const std::string rig_path = seq.path_of(prov["rig_file"].get<std::string>());
  std::error_code ec;
  if (!std::filesystem::is_regular_file(rig_path, ec)) {
    throw FormatError(manifest, "provenance.rig_file",
                      "the rig file " + rig_path + " (the calibration board) does not exist");
  }
  const io::JsonFile f = io::JsonFile::load(rig_path, "omnimeter.rig", 1);
  return vision::board_from_json(f, f.at(f.root(), "board"), "board");
}

AxisMethod axis_method_from_name(const std::string& name) {
  if (name == "paper") return AxisMethod::kPaper;
  if (name == "bundle" || name == "bundle_outside") return AxisMethod::kBundleOutside;
  if (name == "bundle_inside") return AxisMethod::kBundleInside;
  if (name == "bundle_joint") return AxisMethod::kBundleJoint;
  throw InvalidArgument(
      "unknown axis-calibration method '" + name +
      "' (expected paper, bundle, bundle_outside, bundle_inside or bundle_joint)");
}

const char* axis_method_name(AxisMethod m) {
  switch (m) {
    case AxisMethod::kPaper:
      return "paper";
    case AxisMethod::kBundleOutside:
      return "bundle_outside";
    case AxisMethod::kBundleInside:
      return "bundle_inside";
    case AxisMethod::kBundleJoint:
      return "bundle_joint";
  }
  return "paper";
}

OutsideInData outside_in_from_sequence(const std::string& dir, const Checkerboard& board,
                                       SequenceCalibrationReport* report,
                                       const std::function<void(size_t, size_t)>& progress) {
  const Loaded l = load(dir);
  OutsideInData d;
  d.board_points = board.corners_in_board();
  int num_aux = 0;
  for (const auto& [name, cam] : l.cameras) num_aux = std::max(num_aux, aux_index(name) + 1);
  if (num_aux == 0) {
    throw CalibrationError(dir + ": the sequence has no auxiliary camera (aux1, aux2, ...)");
  }
  if (!l.cameras.count("main")) throw CalibrationError(dir + ": the sequence has no main camera");
  d.aux_cameras.resize(num_aux);
  for (const auto& [name, cam] : l.cameras) {
    const int a = aux_index(name);
    if (a >= 0) d.aux_cameras[a] = cam.intrinsics;
  }
  d.main_camera = l.cameras.at("main").intrinsics;
  d.link_camera = 0;
  std::vector<int> link_main_ids, link_aux_ids;
  std::vector<Eigen::Vector2d> link_main_px, link_aux_px;
  // Detection in parallel pairs (each frame is independent), results appended in manifest order.
  struct Detected {
    bool ok = false;
    std::string why;
    BoardView view;
    vision::TargetObservation link;
  };
  auto detect = [&](const io::SequenceFrame& f) {
    Detected r;
    try {
      const camera::Camera& cam = l.cameras.at(f.camera);
      const vpImage<unsigned char> img = vision::read_grey_image(l.seq.path_of(f.image), cam);
      if (f.tag == "link") {
        // The link target must be the only target in view: identical targets could not be told
        // apart between the two cameras.
        std::vector<std::string> refused;
        std::vector<vision::TargetObservation> all =
            vision::detect_dot_targets(img, cam.intrinsics, l.target, {}, &refused);
        if (all.size() != 1) {
          r.why = all.empty() ? (refused.empty() ? "no link target in view" : refused.front())
                              : std::to_string(all.size()) +
                                    " targets in a link frame: the link target cannot be told "
                                    "from the others";
          return r;
        }
        r.link = std::move(all.front());
      } else {
        r.view.camera = aux_index(f.camera);
        if (r.view.camera < 0) {
          r.why = "a sweep frame of a camera that is not auxiliary";
          return r;
        }
        r.view.step = f.step;
        r.view.sweep_axis = f.tag == "axis1" ? 1 : 2;
        r.view.pan_reading_rad = f.pan_reading_rad;
        r.view.tilt_reading_rad = f.tilt_reading_rad;
        // The unbiased corner refinement (docs/vision.md "Corner refinement"): cornerSubPix's
        // error follows each view's geometry, which turns smoothly with the board, so it does
        // not average out and biased the encoder curves (docs/accuracy.md, rig 9).
        r.view.corners_px = vision::detect_checkerboard_corners(img, board).corners_px;
      }
      r.ok = true;
    } catch (const std::exception& e) {
      r.why = e.what();
    }
    return r;
  };
  std::vector<const io::SequenceFrame*> frames;
  for (const io::SequenceFrame& f : l.seq.frames) {
    const bool sweep = f.tag == "axis1" || f.tag == "axis2";
    const bool link = f.tag == "link" && (f.camera == "main" || f.camera == "aux1");
    if (sweep || link) frames.push_back(&f);
  }
  detect_in_pairs(
      frames, detect,
      [&](const io::SequenceFrame& f, Detected& r) {
        if (!r.ok) {
          skip(report, f, r.why);
        } else if (f.tag == "link") {
          (f.camera == "main" ? link_main_ids : link_aux_ids) = r.link.dot_index;
          (f.camera == "main" ? link_main_px : link_aux_px) = r.link.centres_px;
          if (report) report->frames_used++;
        } else {
          d.views.push_back(std::move(r.view));
          if (report) report->frames_used++;
        }
      },
      progress);
  // The link points: dots seen by both cameras.
  const std::vector<Eigen::Vector3d> dots = l.target.dots_in_target();
  std::map<int, Eigen::Vector2d> aux_by_id;
  for (size_t i = 0; i < link_aux_ids.size(); ++i) aux_by_id[link_aux_ids[i]] = link_aux_px[i];
  for (size_t i = 0; i < link_main_ids.size(); ++i) {
    const auto it = aux_by_id.find(link_main_ids[i]);
    if (it == aux_by_id.end()) continue;
    d.link_points.push_back(dots.at(link_main_ids[i]));
    d.link_in_main_px.push_back(link_main_px[i]);
    d.link_in_aux_px.push_back(it->second);
  }
  if (d.link_points.size() < 4) {
    throw CalibrationError(dir +
                           ": no usable link frames (the main camera and aux1 must both see "
                           "the link target at zero readings; " +
                           std::to_string(d.link_points.size()) + " common dots)");
  }
  if (d.views.empty()) throw CalibrationError(dir + ": no board seen in any sweep frame");
  return d;
}

InsideOutData inside_out_from_sequence(const std::string& dir, SequenceCalibrationReport* report,
                                       const std::function<void(size_t, size_t)>& progress) {
  const Loaded l = load(dir);
  if (!l.cameras.count("main")) throw CalibrationError(dir + ": the sequence has no main camera");
  const camera::Camera& cam = l.cameras.at("main");
  InsideOutData d;
  d.camera = cam.intrinsics;
  const std::vector<Eigen::Vector3d> dots = l.target.dots_in_target();
  std::vector<const io::SequenceFrame*> frames;
  for (const io::SequenceFrame& f : l.seq.frames) {
    if (f.camera == "main" && f.tag != "link") frames.push_back(&f);
  }
  // Every target in every frame (identical static targets may share a view); which is which is
  // decided afterwards from the readings (target_association.hpp), not from the frame's tag.
  struct Detected {
    std::string why;
    std::vector<vision::TargetObservation> obs;
  };
  auto detect = [&](const io::SequenceFrame& f) {
    Detected r;
    try {
      const vpImage<unsigned char> img = vision::read_grey_image(l.seq.path_of(f.image), cam);
      std::vector<std::string> refused;
      r.obs = vision::detect_dot_targets(img, cam.intrinsics, l.target, {}, &refused);
      if (r.obs.empty()) r.why = refused.empty() ? "no target in view" : refused.front();
    } catch (const std::exception& e) {
      r.why = e.what();
    }
    return r;
  };
  std::vector<AssociationFrame> seen;
  // Detection two frames at a time (independent frames), results in manifest order.
  detect_in_pairs(
      frames, detect,
      [&](const io::SequenceFrame& f, Detected& r) {
        if (r.obs.empty()) {
          skip(report, f, r.why);
        } else {
          seen.push_back({f.image, f.pan_reading_rad, f.tilt_reading_rad, std::move(r.obs)});
        }
      },
      progress);
  const TargetAssociation assoc = associate_targets(seen, l.target);
  d.targets.assign(static_cast<size_t>(assoc.targets), dots);
  for (size_t k = 0; k < seen.size(); ++k) {
    bool used = false;
    for (size_t i = 0; i < seen[k].detections.size(); ++i) {
      if (assoc.label[k][i] < 0) continue;
      TargetView v;
      v.target = assoc.label[k][i];
      v.pan_reading_rad = seen[k].pan_reading_rad;
      v.tilt_reading_rad = seen[k].tilt_reading_rad;
      v.point_ids = seen[k].detections[i].dot_index;
      v.points_px = seen[k].detections[i].centres_px;
      v.frame = seen[k].name;
      d.views.push_back(std::move(v));
      used = true;
    }
    if (used && report) report->frames_used++;
  }
  if (report) {
    report->skipped.insert(report->skipped.end(), assoc.refused.begin(), assoc.refused.end());
    report->association = assoc.model + "; " + std::to_string(assoc.targets) + " targets, " +
                          std::to_string(assoc.links) + " links, " +
                          std::to_string(assoc.conflicts) + " conflicting links refused";
  }
  if (d.views.empty()) throw CalibrationError(dir + ": no target seen in any main-camera frame");
  return d;
}

void SequenceCalibrationOptions::check() const {
  if (board && (board->inner_cols < 2 || board->inner_rows < 2 || !(board->square_m > 0)))
    throw InvalidArgument(
        "SequenceCalibrationOptions.board: need at least 2x2 inner corners and "
        "a positive square size");
  paper.check();
  bundle.check();
}

Calibration calibrate_from_sequence(const std::string& dir, AxisMethod method,
                                    const SequenceCalibrationOptions& options,
                                    SequenceCalibrationReport* report) {
  options.check();
  if (method == AxisMethod::kBundleJoint) {
    throw InvalidArgument(
        "bundle_joint needs two sequences: an outside-in one, then an inside-out one");
  }
  SequenceCalibrationReport local;
  SequenceCalibrationReport& r = report ? *report : local;
  Calibration cal;
  if (method == AxisMethod::kBundleInside) {
    const InsideOutData d = inside_out_from_sequence(dir, &r, options.progress);
    cal = calibrate_bundle_inside_out(d, options.bundle);
  } else {
    const OutsideInData d = outside_in_from_sequence(
        dir, options.board ? *options.board : sequence_board(dir), &r, options.progress);
    cal = method == AxisMethod::kPaper ? calibrate_paper(d, options.paper)
                                       : calibrate_bundle_outside_in(d, options.bundle);
  }
  cal.provenance.inputs = {dir};
  cal.provenance.notes = std::to_string(r.frames_used) + " frames used, " +
                         std::to_string(r.skipped.size()) + " skipped";
  return cal;
}

Calibration calibrate_from_sequences(const std::vector<std::string>& dirs, AxisMethod method,
                                     const SequenceCalibrationOptions& options,
                                     SequenceCalibrationReport* report) {
  options.check();
  if (method != AxisMethod::kBundleJoint) {
    if (dirs.size() != 1) {
      throw InvalidArgument(std::string("method ") + axis_method_name(method) +
                            " takes one sequence, got " + std::to_string(dirs.size()));
    }
    return calibrate_from_sequence(dirs.front(), method, options, report);
  }
  if (dirs.size() != 2) {
    throw InvalidArgument(
        "bundle_joint takes two sequences (an outside-in one, then an inside-out one), got " +
        std::to_string(dirs.size()));
  }
  SequenceCalibrationReport local;
  SequenceCalibrationReport& r = report ? *report : local;
  const OutsideInData outside = outside_in_from_sequence(
      dirs[0], options.board ? *options.board : sequence_board(dirs[0]), &r, options.progress);
  const size_t outside_frames = r.frames_used, outside_skipped = r.skipped.size();
  const InsideOutData inside = inside_out_from_sequence(dirs[1], &r, options.progress);
  Calibration cal = calibrate_bundle_joint(outside, inside, options.bundle);
  cal.provenance.inputs = dirs;
  const std::string sigma_notes = cal.provenance.notes;
  cal.provenance.notes = "outside-in: " + std::to_string(outside_frames) + " frames used, " +
                         std::to_string(outside_skipped) +
                         " skipped; inside-out: " + std::to_string(r.frames_used - outside_frames) +
                         " frames used, " + std::to_string(r.skipped.size() - outside_skipped) +
                         " skipped" + (sigma_notes.empty() ? "" : "; " + sigma_notes);
  return cal;
}

}  // namespace omni
