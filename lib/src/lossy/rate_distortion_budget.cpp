// The rate-distortion method's budgets (docs/lossy-pass.md §16.5, §16.6):
// the search over the gain, the tie budget and the widening of the pool.
#include <algorithm>
#include <cmath>
#include <string>

#include "lossy/rate_distortion.h"
#include "lsvdag/encoding.h"

namespace lsvdag::detail {
namespace {

// Searches the gain for a budget. `measure` gives a selection's value v
// (its bound of changed voxels, or its bytes), which fits when v <= target;
// `close` says when a fitting one is near enough. With the error budget
// (`moreFits` false) selections fit better with fewer merges, and the one
// wanted takes the most merges that fit; with a byte budget (`moreFits`
// true) they fit better with more, and the one wanted takes the fewest.
//
// First the gain: interpolating in log g between the ends of a bracket
// (regula falsi, Illinois variant), from "every merge" (g = 1e-9) and
// "none" (above the largest gain). Many merges share one gain (a quotient
// of small numbers), so the value jumps there; once the bracket holds only
// that jump, the merges of the gains inside it are taken in order while a
// tie budget of changed voxels allows, and that budget is searched the
// same way.
template <class Measure>
Result<RateDistortionChoice> searchGain(RateDistortion& rd, bool moreFits, const Measure& measure,
                                        double target, double close, bool& reached, bool& everyFits,
                                        double& extreme) {
  RateDistortionChoice best;
  bool haveBest = false;
  // One try: a selection, whether it fits, and its value.
  struct Try {
    double value = 0;
    uint64_t bound = 0;
    bool fits = false;
  };
  // `rank` orders the tries from least to best fitting, to keep the one
  // wanted: the least fitting of those that fit.
  double bestRank = 0;
  auto attempt = [&](double g, double tieGain, uint64_t tieBudget, uint64_t cap,
                     double rank) -> Result<Try> {
    auto sel = rd.select(g, tieGain, tieBudget, cap);
    if (!sel.isOk()) return sel.status();
    ++best.selections;
    Try t;
    LSVDAG_ASSIGN_OR_RETURN(t.value, measure(sel.value()));
    t.bound = sel.value().voxelsBound;
    t.fits = t.value <= target;
    if (t.fits && (!haveBest || rank < bestRank)) {
      best.selection = std::move(sel.value());
      best.gain = tieBudget > 0 ? tieGain : g;
      bestRank = rank;
      haveBest = true;
    }
    return t;
  };
  // s in [0, 1] runs from the worse fitting end to the better: log g from
  // "every merge" to "none" (error), or back (bytes). "None" is known once
  // the first selection has seen every height's best gain.
  const double gEvery = std::log(1e-9);
  double gNone = 0;
  auto gainAt = [&](double s) {
    return std::exp(moreFits ? gNone + (gEvery - gNone) * s : gEvery + (gNone - gEvery) * s);
  };
  double sLo = 0, sHi = 1;
  reached = true;
  everyFits = false;
  LSVDAG_ASSIGN_OR_RETURN(
      Try every, attempt(std::exp(gEvery), std::exp(gEvery), 0, UINT64_MAX, moreFits ? 1 : 0));
  gNone = std::log(std::max(rd.maxGain(), 1e-9) * 1.0001);
  Try none;
  if (moreFits) {
    extreme = every.value;
    if (!every.fits) {
      reached = false;
      return best;
    }
    LSVDAG_ASSIGN_OR_RETURN(none, attempt(std::exp(gNone), std::exp(gNone), 0, UINT64_MAX, 0));
    if (none.fits) return best;  // the scene fits as it is
  } else {
    everyFits = every.fits;
    if (every.fits) return best;
    LSVDAG_ASSIGN_OR_RETURN(none, attempt(std::exp(gNone), std::exp(gNone), 0, UINT64_MAX, 1));
  }
  Try lo = moreFits ? none : every, hi = moreFits ? every : none;
  int side = 0;
  double fLo = lo.value - target, fHi = hi.value - target;  // fLo > 0 >= fHi
  for (int round = 0; round < 40 && hi.value < close; ++round) {
    // Near enough when the two ends' gains agree to 0.5 %: the tie budget
    // below takes what lies between them, best first.
    if (std::abs(std::log(gainAt(sHi)) - std::log(gainAt(sLo))) < 0.005) break;
    double s = sLo + (sHi - sLo) * fLo / (fLo - fHi);
    s = std::clamp(s, sLo + 0.01 * (sHi - sLo), sHi - 0.01 * (sHi - sLo));
    LSVDAG_ASSIGN_OR_RETURN(Try t, attempt(gainAt(s), gainAt(s), 0, UINT64_MAX, s));
    if (t.fits) {
      sHi = s;
      hi = t;
      fHi = t.value - target;
      if (side == 1) fLo /= 2;
      side = 1;
    } else {
      sLo = s;
      lo = t;
      fLo = t.value - target;
      if (side == -1) fHi /= 2;
      side = -1;
    }
  }
  if (hi.value >= close) return best;
  // The jump: the selection with fewer merges, plus those of the gains
  // between the two ends while a tie budget of changed voxels allows.
  const double gFew = moreFits ? gainAt(sLo) : gainAt(sHi);
  const double gMore = moreFits ? gainAt(sHi) : gainAt(sLo);
  if (!moreFits) {
    // The error budget: everything the bound allows beyond the fitting end.
    const uint64_t allowed = static_cast<uint64_t>(target);
    LSVDAG_RETURN_IF_ERROR(
        attempt(gFew, gMore, allowed - hi.bound, allowed, (sLo + sHi) / 2).status());
    return best;
  }
  // The byte budget: the least tie budget that fits, in [0, the jump's bound].
  double tLo = 0, tHi = static_cast<double>(hi.bound - std::min(hi.bound, lo.bound)) + 1;
  const double tMax = tHi;
  fLo = lo.value - target;
  side = 0;
  for (int round = 0; round < 30 && tHi - tLo > 1; ++round) {
    double t = tLo + (tHi - tLo) * fLo / (fLo - fHi);
    t = std::clamp(t, tLo + 0.01 * (tHi - tLo), tHi - 0.01 * (tHi - tLo));
    LSVDAG_ASSIGN_OR_RETURN(Try r, attempt(gFew, gMore, static_cast<uint64_t>(t), UINT64_MAX,
                                           sLo + (sHi - sLo) * t / (tMax + 1)));
    if (r.fits) {
      tHi = t;
      fHi = r.value - target;
      if (side == 1) fLo /= 2;
      side = 1;
      if (r.value >= close) break;
    } else {
      tLo = t;
      fLo = r.value - target;
      if (side == -1) fHi /= 2;
      side = -1;
    }
  }
  return best;
}

}  // namespace

Dag selectedScene(const Dag& dag, const SymmetricClasses* classes,
                  const RateDistortionSelection& selection) {
  return classes ? applyClassRewire(*classes, selection.rewire, selection.transforms)
                 : reduceRewired(dag, selection.rewire);
}

namespace {

// chooseRateDistortion() on rank 0, or in one process (`comm` null).
Result<RateDistortionChoice> choose(const Dag& dag, const std::vector<std::vector<uint64_t>>& erc,
                                    const LossyOptions& options, uint64_t allowedVoxels,
                                    int threads, const SymmetricClasses* classes,
                                    std::vector<std::vector<uint64_t>>* releasable,
                                    Communicator* comm, uint64_t& sent) {
  const bool budget = options.maxError >= 0 || options.maxBytes > 0;
  // Keeping every height's targets costs about 80 bytes per node.
  const bool keep =
      budget && (options.memoryLimit == 0 || dag.totalNodes() * 80 <= options.memoryLimit / 2);
  if (!budget) {
    RateDistortion rd(dag, erc, options, effectiveDiffFactor(options),
                      effectiveMaxRefCount(options), threads, false, classes);
    rd.releaseAsItGoes(releasable);
    if (comm) rd.acrossRanks(*comm, sent);
    RateDistortionChoice choice;
    LSVDAG_ASSIGN_OR_RETURN(choice.selection, rd.select(options.minGain));
    choice.gain = options.minGain;
    choice.selections = 1;
    return choice;
  }
  // A budget the pool of merges at p cannot use up widens the pool (p
  // doubled, up to 16) unless p was given.
  const double allowed = static_cast<double>(allowedVoxels);
  const double budgetBytes = static_cast<double>(options.maxBytes);
  for (double p = effectiveDiffFactor(options);; p *= 2) {
    const bool canWiden = !options.diffFactor && p * 2 <= 16;
    RateDistortion r(dag, erc, options, p, effectiveMaxRefCount(options), threads, keep, classes);
    if (comm) r.acrossRanks(*comm, sent);
    LSVDAG_RETURN_IF_ERROR(r.prepare());
    bool reached = true, everyFits = false;
    double extreme = 0;
    RateDistortionChoice choice;
    if (options.maxError >= 0) {
      LSVDAG_ASSIGN_OR_RETURN(choice, searchGain(
                                          r, false,
                                          [](const RateDistortionSelection& s) -> Result<double> {
                                            return static_cast<double>(s.voxelsBound);
                                          },
                                          allowed, allowed * 0.9999, reached, everyFits, extreme));
      if (everyFits && canWiden &&
          static_cast<double>(choice.selection.voxelsBound) < allowed * 0.99)
        continue;
      return choice;
    }
    LSVDAG_ASSIGN_OR_RETURN(
        choice, searchGain(
                    r, true,
                    [&](const RateDistortionSelection& s) -> Result<double> {
                      const Dag reduced = selectedScene(dag, classes, s);
                      LSVDAG_ASSIGN_OR_RETURN(
                          const uint64_t b, encodedBytes(reduced, options.bytesEncoding, threads));
                      return static_cast<double>(b);
                    },
                    budgetBytes, budgetBytes * 0.995, reached, everyFits, extreme));
    if (reached) return choice;
    if (canWiden) continue;
    return Status(StatusCode::kOutOfRange,
                  "the byte budget of " + std::to_string(options.maxBytes) +
                      " bytes cannot be reached: with every merge the scene still takes " +
                      std::to_string(static_cast<uint64_t>(extreme)) + " bytes in " +
                      encodingName(options.bytesEncoding));
  }
}

}  // namespace

Result<RateDistortionChoice> chooseRateDistortion(
    const Dag& dag, const std::vector<std::vector<uint64_t>>& erc, const LossyOptions& options,
    uint64_t allowedVoxels, int threads, const SymmetricClasses* classes,
    std::vector<std::vector<uint64_t>>* releasable, uint64_t* sentBytes) {
  Communicator* comm =
      options.communicator && options.communicator->size() > 1 ? options.communicator : nullptr;
  uint64_t sent = 0;
  if (!comm)
    return choose(dag, erc, options, allowedVoxels, threads, classes, releasable, nullptr, sent);
  if (comm->rank() != 0) {
    const Status s = RateDistortion::serve(dag, erc, options, effectiveMaxRefCount(options),
                                           threads, classes, *comm, sent);
    if (sentBytes) *sentBytes += sent;
    LSVDAG_RETURN_IF_ERROR(s);
    return RateDistortionChoice{};
  }
  Result<RateDistortionChoice> chosen =
      choose(dag, erc, options, allowedVoxels, threads, classes, releasable, comm, sent);
  const Status done = RateDistortion::finish(*comm, chosen.status(), sent);
  if (sentBytes) *sentBytes += sent;
  LSVDAG_RETURN_IF_ERROR(done);
  return chosen;
}

}  // namespace lsvdag::detail
