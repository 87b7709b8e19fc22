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
  const size_t n = t.cue_dots.size();
  if (observed_cue.size() != n || n < 3) return out;
  const auto xy = cue_xy(t);
  // A non-collinear triple of the target's cue fixes an affine map.
  size_t i0 = 0, i1 = 1, i2 = n;
  for (size_t k = 2; k < n && i2 == n; ++k) {
    const long cr =
        static_cast<long>(xy[i1].first - xy[i0].first) * (xy[k].second - xy[i0].second) -
        static_cast<long>(xy[i1].second - xy[i0].second) * (xy[k].first - xy[i0].first);
    if (cr != 0) i2 = k;
  }
  if (i2 == n) return out;
  const int t1x = xy[i1].first - xy[i0].first, t1y = xy[i1].second - xy[i0].second;
  const int t2x = xy[i2].first - xy[i0].first, t2y = xy[i2].second - xy[i0].second;
  const long tdet = static_cast<long>(t1x) * t2y - static_cast<long>(t2x) * t1y;
  auto obs_sorted = observed_cue;
  std::sort(obs_sorted.begin(), obs_sorted.end());
  for (size_t a = 0; a < n; ++a)
    for (size_t b = 0; b < n; ++b)
      for (size_t c = 0; c < n; ++c) {
        if (a == b || b == c || a == c) continue;
        const long o1x = observed_cue[b].first - observed_cue[a].first;
        const long o1y = observed_cue[b].second - observed_cue[a].second;
        const long o2x = observed_cue[c].first - observed_cue[a].first;
        const long o2y = observed_cue[c].second - observed_cue[a].second;
        // M = [o1 o2]·[t1 t2]⁻¹, [t1 t2]⁻¹ = [[t2y, −t2x], [−t1y, t1x]] / tdet.
        const long ma = o1x * t2y - o2x * t1y, mb = -o1x * t2x + o2x * t1x;
        const long mc = o1y * t2y - o2y * t1y, md = -o1y * t2x + o2y * t1x;
        if (ma % tdet || mb % tdet || mc % tdet || md % tdet) continue;
        const LatticeMap m{static_cast<int>(ma / tdet), static_cast<int>(mb / tdet),
                           static_cast<int>(mc / tdet), static_cast<int>(md / tdet)};
        if (std::abs(m.det()) != 1) continue;
        const auto p0 = m.apply(xy[i0].first, xy[i0].second);
        const int ox = observed_cue[a].first - p0.first, oy = observed_cue[a].second - p0.second;
        auto img = transformed_sorted(m, xy);
        for (auto& p : img) p = {p.first + ox, p.second + oy};
        std::sort(img.begin(), img.end());
        if (img != obs_sorted) continue;
        const bool dup = std::any_of(out.begin(), out.end(), [&](const CueMatch& q) {
          return q.map.a == m.a && q.map.b == m.b && q.map.c == m.c && q.map.d == m.d &&
                 q.offset_x == ox && q.offset_y == oy;
        });
        if (!dup) out.push_back({m, ox, oy});
      }
  return out;
}

int choose_cue_match(const DotTarget& t, const std::vector<CueMatch>& matches,
                     const std::vector<std::pair<int, int>>& pts) {
  int best = -1, best_count = -1, ties = 0;
  for (size_t k = 0; k < matches.size(); ++k) {
    const LatticeMap inv = matches[k].map.inverse();
    int count = 0;
    for (const auto& p : pts) {
      const auto cr = inv.apply(p.first - matches[k].offset_x, p.second - matches[k].offset_y);
      if (cr.first >= 0 && cr.first < t.cols && cr.second >= 0 && cr.second < t.rows) ++count;
    }
    if (count > best_count) {
      best_count = count;
      best = static_cast<int>(k);
      ties = 0;
    } else if (count == best_count) {
      ++ties;
    }
  }
  return ties ? -1 : best;
}

}  // namespace omni::vision
