#pragma once
// What a long relaxation is doing, for whoever watches it (the CLI's progress line and its -v
// energy lines). The library never prints: a caller opens a ScopedRelaxProgress around the work,
// and every relaxation run on that thread inside the scope (a Fabric built with relax, directly
// or through the Python module) reports to its callback. A scope rather than a FabricSpec field,
// because an observer is not part of what the fabric is: two specs that differ only in who
// watches them build the same fabric.

#include <functional>
#include <string>

namespace knitsim {

//! One report, after each round of minimisation (at most a few thousand solver iterations).
struct RelaxProgress {
  std::string method;            //!< "physical"
  int stage = 0;                 //!< radius-continuation stage, from 1
  bool finalStage = false;       //!< the contact radius has reached the yarn diameter
  double radiusFraction = 0.0;   //!< the contact floor this stage, as a fraction of d
  int iterations = 0;            //!< solver iterations so far, all stages
  int maxIterations = 0;         //!< the budget
  double energy = 0.0;           //!< the objective (bending + contact + length terms), EI/L
  double gradientNorm = 0.0;     //!< of the objective, normalised variables
  double gradientTolerance = 0.0;//!< what converged means
  double maxStretch = 0.0;       //!< the worst cell's relative length error
  double seconds = 0.0;          //!< since the relaxation started
};

using RelaxProgressCallback = std::function<void(const RelaxProgress&)>;

//! Relaxations on this thread report to `callback` while the object lives. Scopes nest: the
//! innermost one is told. Not copyable or movable; open it on the thread that does the work.
class ScopedRelaxProgress {
 public:
  explicit ScopedRelaxProgress(RelaxProgressCallback callback);
  ~ScopedRelaxProgress();
  ScopedRelaxProgress(const ScopedRelaxProgress&) = delete;
  ScopedRelaxProgress& operator=(const ScopedRelaxProgress&) = delete;

 private:
  RelaxProgressCallback callback_;
  const ScopedRelaxProgress* outer_;
  friend void reportRelaxProgress(const RelaxProgress& progress);
};

//! Tells the innermost scope of this thread, if any; an exception from the callback propagates
//! (so a caller can stop a relaxation by throwing).
void reportRelaxProgress(const RelaxProgress& progress);

}  // namespace knitsim
