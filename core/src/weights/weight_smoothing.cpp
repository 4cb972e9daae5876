// Weight smoothing (Eqn. 3.3), exact or sampled; see weight_smoothing.h.
#include "weights/weight_smoothing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "tensepose/core/geodesic.h"

namespace tp {
namespace {

// Visit budget of the smoothing searches. A settled vertex costs ~0.1-0.2 us (memory bound on
// large meshes), so kVisitsPerVertex = 32 keeps the centre searches of a 1M-face mesh (500k
// vertices) near 2-3 s of one core; the centre selection, the tent floods and the blend add
// ~10-20 visits per vertex. kMinVisits lets small meshes (up to ~0.3 s of one core) be exact.
// kMaxSpacing caps h / Gamma: beyond it the blend error grows past ~0.1 and the floods (whose
// cost per vertex grows with the centres within 2h on limb-like shapes) dominate; a mesh whose
// Gamma-balls are so large that the budget would ask for more spacing exceeds the budget.
constexpr std::int64_t kMinVisits = std::int64_t{1} << 21;
constexpr std::int64_t kVisitsPerVertex = 32;
constexpr double kMaxSpacing = 0.4;
constexpr int kBallSamples = 8;  // Gamma-balls measured to estimate B
constexpr std::int64_t kVertexChunk = 512;
constexpr std::int64_t kCentreChunk = 4;

// Per-joint sums for one row, sparse over the joints actually touched.
class JointAccumulator {
 public:
  explicit JointAccumulator(std::int32_t joints) : sum_(joints, 0.0), active_(joints, 0) {}

  void add(std::int32_t joint, double w) {
    if (!active_[joint]) {
      active_[joint] = 1;
      used_.push_back(joint);
    }
    sum_[joint] += w;
  }

  // Appends the `keep` largest positive sums, renormalised to 1, joints ascending, and clears.
  // An all-zero row (zero-area neighbourhood) becomes `fallback` with weight 1.
  std::int32_t emit(int keep, std::int32_t fallback, std::vector<std::int32_t>& joints,
                    std::vector<double>& weights) {
    row_.clear();
    for (std::int32_t j : used_) {
      if (sum_[j] > 0.0) row_.emplace_back(sum_[j], j);
      sum_[j] = 0.0;
      active_[j] = 0;
    }
    used_.clear();
    if (row_.empty()) row_.emplace_back(1.0, fallback);
    if (static_cast<int>(row_.size()) > keep) {
      std::nth_element(row_.begin(), row_.begin() + keep, row_.end(),
                       [](const auto& a, const auto& b) {
                         return a.first > b.first || (a.first == b.first && a.second < b.second);
                       });
      row_.resize(keep);
    }
    std::sort(row_.begin(), row_.end(),
              [](const auto& a, const auto& b) { return a.second < b.second; });
    double total = 0.0;
    for (const auto& [w, j] : row_) total += w;
    for (const auto& [w, j] : row_) {
      joints.push_back(j);
      weights.push_back(w / total);
    }
    return static_cast<std::int32_t>(row_.size());
  }

 private:
  std::vector<double> sum_;
  std::vector<char> active_;
  std::vector<std::int32_t> used_;
  std::vector<std::pair<double, std::int32_t>> row_;
};

struct Scratch {
  Scratch(const MeshTopology& topology, std::int32_t joints) : search(topology), acc(joints) {}
  GeodesicSearch search;
  JointAccumulator acc;
};

// Rows of one chunk of consecutive items (vertices or centres).
struct RowBlock {
  std::vector<std::int32_t> count, joint;
  std::vector<double> weight;
};

SkinWeights assemble(std::vector<RowBlock>& blocks) {
  SkinWeights out;
  out.offsets.push_back(0);
  for (RowBlock& b : blocks) {
    for (std::int32_t c : b.count) out.offsets.push_back(out.offsets.back() + c);
    out.joint.insert(out.joint.end(), b.joint.begin(), b.joint.end());
    out.weight.insert(out.weight.end(), b.weight.begin(), b.weight.end());
    b = RowBlock{};
  }
  return out;
}

SkinWeights one_hot(const std::vector<std::int32_t>& region) {
  SkinWeights out;
  out.offsets.push_back(0);
  for (std::int32_t r : region) {
    if (r >= 0) {
      out.joint.push_back(r);
      out.weight.push_back(1.0);
    }
    out.offsets.push_back(static_cast<std::int32_t>(out.joint.size()));
  }
  return out;
}

// A centre's blend into one vertex: tent weight, and whether the vertex's Gamma-ball is known
// to lie inside one region.
struct Contribution {
  std::int32_t vertex, centre;
  float tent;
  bool pure;
};

class Smoother {
 public:
  Smoother(const MeshTopology& topology, const std::vector<std::int32_t>& region,
           const std::vector<double>& radius, std::int32_t num_joints, const WeightOptions& options,
           ProgressReporter& progress, double lo, double hi)
      : topology_(topology),
        region_(region),
        radius_(radius),
        options_(options),
        progress_(progress),
        lo_(lo),
        hi_(hi),
        n_(static_cast<std::int32_t>(region.size())),
        threads_(worker_count(options.threads)) {
    for (int t = 0; t < threads_; ++t) scratch_.emplace_back(topology, num_joints);
    gamma_ = 0.0;
    for (std::int32_t v = 0; v < n_; ++v) {
      if (region_[v] >= 0) gamma_ = std::max(gamma_, radius_[v]);
    }
  }

  bool run(SmoothedWeights& out) {
    std::vector<std::int32_t> referenced;
    for (std::int32_t v = 0; v < n_; ++v) {
      if (region_[v] >= 0) referenced.push_back(v);
    }
    const double ball = mean_ball_size(referenced);
    if (ball < 0) return false;
    const auto nref = static_cast<double>(referenced.size());
    const double budget = std::max<double>(kMinVisits, kVisitsPerVertex * nref);
    if (options_.smoothing_spacing <= 0.0 && nref * ball <= budget) return exact(out);
    return sampled(ball, budget, out);
  }

 private:
  void phase(double a, double b) {
    progress_.set_phase(lo_ + (hi_ - lo_) * a, lo_ + (hi_ - lo_) * b);
  }

  bool chunks(std::int64_t n, std::int64_t chunk,
              const std::function<void(int, std::int64_t, std::int64_t)>& task) {
    return parallel_chunks(n, chunk, threads_, task, progress_, options_.cancel);
  }

  // Mean number of vertices in a ball of the largest radius, over kBallSamples evenly spread
  // vertices (an upper bound of the searches' cost, as with the paper's single Gamma); -1 when
  // cancelled.
  double mean_ball_size(const std::vector<std::int32_t>& referenced) {
    if (referenced.empty()) return 0.0;
    phase(0.0, 0.02);
    const int samples = static_cast<int>(std::min<std::size_t>(kBallSamples, referenced.size()));
    std::vector<std::int64_t> size(samples, 0);
    const bool ok = chunks(samples, 1, [&](int w, std::int64_t b, std::int64_t) {
      const std::int32_t v = referenced[(2 * b + 1) * referenced.size() / (2 * samples)];
      size[b] = scratch_[w].search.run(std::span(&v, 1), gamma_);
    });
    if (!ok) return -1.0;
    double total = 0.0;
    for (std::int64_t s : size) total += static_cast<double>(s);
    return total / samples;
  }

  bool exact(SmoothedWeights& out) {
    phase(0.02, 1.0);
    std::vector<RowBlock> blocks((n_ + kVertexChunk - 1) / kVertexChunk);
    const bool ok = chunks(n_, kVertexChunk, [&](int w, std::int64_t b, std::int64_t e) {
      Scratch& s = scratch_[w];
      RowBlock& block = blocks[b / kVertexChunk];
      for (auto v = static_cast<std::int32_t>(b); v < e; ++v) {
        if (region_[v] < 0) {
          block.count.push_back(0);
          continue;
        }
        const double r = radius_[v];
        s.search.run(std::span(&v, 1), r, [&](std::int32_t u, double t) {
          if (t < r) s.acc.add(region_[u], topology_.vertex_area[u] * (1.0 - t / r));
          return true;
        });
        block.count.push_back(
            s.acc.emit(options_.max_influences, region_[v], block.joint, block.weight));
      }
    });
    if (!ok) return false;
    out.weights = assemble(blocks);
    return true;
  }

  // Greedy centres h apart: a vertex becomes a centre when no centre is within h of it.
  bool select_centres(double h, std::vector<std::int32_t>& centres) {
    centres.clear();
    std::vector<char> covered(n_, 0);
    GeodesicSearch& search = scratch_[0].search;
    for (std::int32_t v = 0; v < n_; ++v) {
      if (region_[v] < 0 || covered[v]) continue;
      if ((centres.size() & 1023) == 1023) {
        if (is_cancelled(options_.cancel)) return false;
        progress_.report(static_cast<double>(v) / n_);
      }
      centres.push_back(v);
      search.run(std::span(&v, 1), h, [&](std::int32_t u, double) {
        covered[u] = 1;
        return true;
      });
    }
    return true;
  }

  // h / Gamma such that #centres * B * (1 + h/Gamma)^2 = budget, with #centres = c / x^2.
  static double spacing_for(double c, double ball, double budget) {
    const double s = std::sqrt(budget / (c * ball));
    return s <= 1.0 + 1.0 / kMaxSpacing ? kMaxSpacing : 1.0 / (s - 1.0);
  }

  // Sampled smoothing: exact Eqn. 3.3 at centres h apart, blended into every vertex by tents.
  bool sampled(double ball, double budget, SmoothedWeights& out) {
    std::vector<std::int32_t> centres;
    const double h = spacing_and_centres(ball, budget, centres);
    if (h < 0) return false;
    std::vector<double> foreign;
    SkinWeights centre_weights;
    if (!weigh_centres(centres, h, foreign, centre_weights)) return false;
    Tents tents;
    if (!tent_lists(centres, h, foreign, tents)) return false;
    if (!blend(centre_weights, tents, out.weights)) return false;
    out.centres = static_cast<std::int64_t>(centres.size());
    out.spacing = h;
    return true;
  }

  // The spacing h and its greedy centres; -1 when cancelled. First guess: one centre per h^2 of
  // area; then recalibrated on the centres found.
  double spacing_and_centres(double ball, double budget, std::vector<std::int32_t>& centres) {
    const bool automatic = options_.smoothing_spacing <= 0.0;
    double x = automatic ? spacing_for(topology_.total_area / (gamma_ * gamma_), ball, budget)
                         : options_.smoothing_spacing;
    phase(0.02, 0.06);
    if (!select_centres(x * gamma_, centres)) return -1.0;
    if (automatic) {
      const double refined = spacing_for(static_cast<double>(centres.size()) * x * x, ball, budget);
      if (std::abs(refined - x) > 0.15 * x) {
        x = refined;
        phase(0.06, 0.1);
        if (!select_centres(x * gamma_, centres)) return -1.0;
      }
    }
    return x * gamma_;
  }

  // Exact Eqn. 3.3 at each centre, and the distance to the first vertex of another region.
  bool weigh_centres(const std::vector<std::int32_t>& centres, double h,
                     std::vector<double>& foreign, SkinWeights& centre_weights) {
    phase(0.1, 0.75);
    const auto nc = static_cast<std::int64_t>(centres.size());
    foreign.assign(centres.size(), 0.0);
    std::vector<RowBlock> blocks((nc + kCentreChunk - 1) / kCentreChunk);
    const auto all = std::numeric_limits<int>::max();
    const bool ok = chunks(nc, kCentreChunk, [&](int w, std::int64_t b, std::int64_t e) {
      Scratch& s = scratch_[w];
      RowBlock& block = blocks[b / kCentreChunk];
      for (std::int64_t c = b; c < e; ++c) {
        const std::int32_t v = centres[c];
        const double r = radius_[v], reach = r + h;
        bool found = false;
        foreign[c] = reach;
        s.search.run(std::span(&v, 1), reach, [&](std::int32_t u, double t) {
          if (t < r) s.acc.add(region_[u], topology_.vertex_area[u] * (1.0 - t / r));
          if (!found && region_[u] != region_[v]) {
            found = true;
            foreign[c] = t;
          }
          return !(found && t >= r);
        });
        block.count.push_back(s.acc.emit(all, region_[v], block.joint, block.weight));
      }
    });
    if (!ok) return false;
    centre_weights = assemble(blocks);
    return true;
  }

  // Per vertex, the tent weights of the centres within 2h (CSR: tents[first[v] .. first[v+1]))
  // and whether one of them is pure (its region's weight alone reaches the vertex).
  struct Tents {
    std::vector<std::int64_t> first;
    std::vector<char> pure;
    std::vector<std::pair<std::int32_t, float>> tents;
  };

  bool tent_lists(const std::vector<std::int32_t>& centres, double h,
                  const std::vector<double>& foreign, Tents& out) {
    phase(0.75, 0.85);
    const auto nc = static_cast<std::int64_t>(centres.size());
    const double tent_radius = 2.0 * h;
    std::vector<std::vector<Contribution>> floods((nc + kCentreChunk - 1) / kCentreChunk);
    const bool ok = chunks(nc, kCentreChunk, [&](int w, std::int64_t b, std::int64_t e) {
      std::vector<Contribution>& list = floods[b / kCentreChunk];
      for (std::int64_t c = b; c < e; ++c) {
        const std::int32_t v = centres[c];
        scratch_[w].search.run(std::span(&v, 1), tent_radius, [&](std::int32_t u, double t) {
          if (t < tent_radius) {
            list.push_back({u, static_cast<std::int32_t>(c),
                            static_cast<float>(1.0 - t / tent_radius),
                            t + radius_[u] <= foreign[c]});
          }
          return true;
        });
      }
    });
    if (!ok) return false;
    std::vector<std::int64_t>& first = out.first;
    first.assign(n_ + 1, 0);
    out.pure.assign(n_, 0);
    for (const auto& list : floods) {
      for (const Contribution& k : list) {
        ++first[k.vertex + 1];
        out.pure[k.vertex] |= static_cast<char>(k.pure);
      }
    }
    for (std::int32_t v = 0; v < n_; ++v) first[v + 1] += first[v];
    out.tents.resize(first[n_]);
    std::vector<std::int64_t> fill(first.begin(), first.end() - 1);
    for (auto& list : floods) {
      for (const Contribution& k : list) out.tents[fill[k.vertex]++] = {k.centre, k.tent};
      list = {};
    }
    return true;
  }

  // Blends the centres' weights into every vertex.
  bool blend(const SkinWeights& centre_weights, const Tents& tents, SkinWeights& weights) {
    phase(0.85, 1.0);
    std::vector<RowBlock> rows((n_ + kVertexChunk - 1) / kVertexChunk);
    const bool ok = chunks(n_, kVertexChunk, [&](int w, std::int64_t b, std::int64_t e) {
      JointAccumulator& acc = scratch_[w].acc;
      RowBlock& block = rows[b / kVertexChunk];
      for (auto v = static_cast<std::int32_t>(b); v < e; ++v) {
        if (region_[v] < 0) {
          block.count.push_back(0);
          continue;
        }
        if (!tents.pure[v]) {
          for (std::int64_t k = tents.first[v]; k < tents.first[v + 1]; ++k) {
            const auto [c, tent] = tents.tents[k];
            for (std::int32_t i = centre_weights.offsets[c]; i < centre_weights.offsets[c + 1];
                 ++i) {
              acc.add(centre_weights.joint[i], tent * centre_weights.weight[i]);
            }
          }
        }
        block.count.push_back(
            acc.emit(options_.max_influences, region_[v], block.joint, block.weight));
      }
    });
    if (!ok) return false;
    weights = assemble(rows);
    return true;
  }

  const MeshTopology& topology_;
  const std::vector<std::int32_t>& region_;
  const std::vector<double>& radius_;
  const WeightOptions& options_;
  ProgressReporter& progress_;
  double lo_, hi_;
  std::int32_t n_;
  double gamma_;  // largest radius_ of a referenced vertex: the scale of h
  int threads_;
  std::vector<Scratch> scratch_;
};

}  // namespace

bool smooth_weights(const MeshTopology& topology, const std::vector<std::int32_t>& region,
                    const std::vector<double>& radius, std::int32_t num_joints,
                    const WeightOptions& options, ProgressReporter& progress, double progress_lo,
                    double progress_hi, SmoothedWeights& out) {
  if (options.gamma == 0.0) {
    out.weights = one_hot(region);
    return true;
  }
  Smoother smoother(topology, region, radius, num_joints, options, progress, progress_lo,
                    progress_hi);
  return smoother.run(out);
}

}  // namespace tp
