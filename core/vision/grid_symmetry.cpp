// D4 symmetries of the dot lattice (see grid_symmetry.hpp).
#include "core/vision/grid_symmetry.hpp"

#include <algorithm>

namespace omni::vision {

const std::array<LatticeMap, 8>& d4() {
  static const std::array<LatticeMap, 8> maps = {{{1, 0, 0, 1},
                                                  {0, -1, 1, 0},
                                                  {-1, 0, 0, -1},
                                                  {0, 1, -1, 0},
                                                  {-1, 0, 0, 1},
                                                  {1, 0, 0, -1},
                                                  {0, 1, 1, 0},
                                                  {0, -1, -1, 0}}};
  return maps;
}

namespace {

std::vector<std::pair<int, int>> transformed_sorted(const LatticeMap& m,
                                                    const std::vector<std::pair<int, int>>& xy) {
  std::vector<std::pair<int, int>> out;
  out.reserve(xy.size());
  for (const auto& p : xy) out.push_back(m.apply(p.first, p.second));
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::pair<int, int>> cue_xy(const DotTarget& t) {
  std::vector<std::pair<int, int>> xy;
  for (const auto& rc : t.cue_dots) xy.emplace_back(rc.second, rc.first);
  return xy;
}

}  // namespace

bool cue_is_symmetric(const DotTarget& t) {
  const auto xy = cue_xy(t);
  const auto ref = transformed_sorted(d4()[0], xy);
  for (size_t k = 1; k < 8; ++k) {
    const LatticeMap& m = d4()[k];
    // Image of the grid box [0, cols−1]×[0, rows−1]; it must be the same box after translation.
    const auto c0 = m.apply(0, 0);
    const auto c1 = m.apply(t.cols - 1, t.rows - 1);
    const int w = std::abs(c1.first - c0.first) + 1;
    const int h = std::abs(c1.second - c0.second) + 1;
    if (w != t.cols || h != t.rows) continue;  // this map does not carry the grid onto itself
    const int ox = -std::min(c0.first, c1.first);
    const int oy = -std::min(c0.second, c1.second);
    auto img = transformed_sorted(m, xy);
    for (auto& p : img) p = {p.first + ox, p.second + oy};
    std::sort(img.begin(), img.end());
    if (img == ref) return true;
  }
  return false;
}

std::vector<CueMatch> match_cue(const DotTarget& t,
                                const std::vector<std::pair<int, int>>& observed_cue) {
  std::vector<CueMatch> out;
  if (observed_cue.size() != t.cue_dots.size() || observed_cue.empty()) return out;
  auto obs = observed_cue;
  std::sort(obs.begin(), obs.end());
  const auto xy = cue_xy(t);
  for (const auto& m : d4()) {
    const auto img = transformed_sorted(m, xy);
    const int ox = obs[0].first - img[0].first;
    const int oy = obs[0].second - img[0].second;
    bool ok = true;
    for (size_t i = 0; i < img.size() && ok; ++i)
      ok = img[i].first + ox == obs[i].first && img[i].second + oy == obs[i].second;
    if (ok) out.push_back({m, ox, oy});
  }
  return out;
}

}  // namespace omni::vision
