#pragma once
// Physical relaxation (`--relax=physical`): the fabric's repeat relaxed as elastic rods. Every yarn
// of every course of the repeat is a rod along its periodic cubic curve, and the shape is the
// minimum of
//   E = EI ∫ κ² ds                                   bending, sampled, with guards where the
//                                                    samples cannot see it: neighbouring samples
//                                                    turning by more than 120° cost at least a
//                                                    hairpin of diameter d, a sample slower than
//                                                    a tenth of its cell's mean speed a barrier
//     + Σ barrier(|X_i - X_j| ; floor, activation)   contact between sampled points of different
//                                                    stretches of yarn (other yarns, far parts of
//                                                    one yarn, periodic images in x and y)
//     + Σ_cells λ_c g_c + μ/2 g_c²                   length: g_c = (ℓ_c - L_c) / L_c, augmented
//                                                    Lagrangian, so each cell holds its yarn
//     + Σ k c² max(0, c·floor/2 - σ Δz)²             crossing sides: a knit's (σ = +1) or purl's
//                                                    (-1) legs against the head it is pulled
//                                                    through, where they meet in xy (side())
//     [+ k_a Σ w |X - X_start|²                      only for a bare --relax on a chart with
//                                                    tucks or misses or a knitout body with
//                                                    moved loops: an anchor to the start,
//                                                    PhysicalRelaxOptions::anchor (anchor());
//                                                    --relax=physical on such a chart lowers
//                                                    k_a stage by stage to 0 (anchorRelease)]
//     [+ Σ_p μ N_p (√(|t_p|² + ε²) - ε)              only with PhysicalRelaxOptions::friction
//                                                    μ > 0: static friction on the contact pairs
//                                                    p of the anchor continuation's first
//                                                    stationary (anchored) state, t_p their slip
//                                                    from it across their normal (friction())]
//     [- F · n · rows · C                            only with PhysicalRelaxOptions::takeDown
//                                                    F > 0 and while its load is on: the
//                                                    take-down pulling each of the n wales
//                                                    along its length (takeDown())]
// over the control points of every yarn AND the repeat's width and course spacing: the period
// is free (periodic boundary with zero stress), so the fabric finds its own width and length.
// At zero external load only the shape matters, so EI = 1 and lengths are in units of the stitch
// length L inside the solver; the energies reported are in those units (EI/L).
//
// The variables are the B-spline control points, not the data points: the curve is linear in
// them with 4 non-zero basis functions per point, so every energy and gradient costs O(samples),
// and the data points of the relaxed curve are its values at the unchanged parameters
// (interpolating them again with those parameters gives back the same curve, the interpolation
// being unique). The knot vector (the parameters) stays the start geometry's.
//
// The topology is held by a continuation in the yarn radius: the contact barrier is infinite at a
// floor below the start geometry's smallest distance, and floor and activation distance grow
// stage by stage to the yarn diameter, so yarns never pass through each other; a trial step that
// would move any control point by more than a fraction of the floor is refused (infinite energy)
// so no step jumps one yarn across another between samples. At the end the crossings in the xy
// projection are checked: the oriented crossing signs of every pair of courses (twice their linking
// number per period) must be unchanged, which a yarn passing through another would change.
// Crossings themselves may appear and vanish in pairs as strands slide over each other (a rib's
// knit wales cover its purl wales), so their list is not compared one by one. Patterns whose
// knit-purl transitions the geometry stage does not interlace are interlaced first (the feet of
// those loops moved to the other side of the loop below; physical.cpp, interlacedStart).
//
// The mechanics stage depends on the stitch pattern and the geometry stage only.

#include <Eigen/Core>
#include <array>
#include <map>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <vector>

#include "knitsim/geometry/loop_model.hpp"
#include "knitsim/geometry/stitch_geometry.hpp"
#include "knitsim/stitch/loop_moves.hpp"
#include "knitsim/stitch/stitch_pattern.hpp"

namespace knitsim {

struct PhysicalRelaxOptions {
  int samplesPerSpan = 4;        //!< Gauss-Legendre points per knot span (16 spans a cell)
  double clearanceMargin = 1e-3; //!< the clearance reached is at least d·(1 - margin)
  double activation = 0.04;      //!< contact acts from d·(1 + activation) inwards
  double maxStretch = 2e-3;      //!< the cells' relative length error aimed at (< 0.5 %)
  //! Converged: the gradient norm (normalised variables) at most this times 1 + the start's
  //! bending energy; LBFGS aims 100 times lower.
  double gradientTolerance = 1e-4;
  //! LBFGS iterations over all stages together (seed's repeat takes 87 021 at the default yarn)
  int maxIterations = 100000;
  int maxStages = 60;            //!< radius continuation stages
  //! Iterations each stage of the radius continuation before the final one may take: those
  //! stages only make room for the next radius and need not be stationary.
  int stageIterations = 3000;
  //! When the gradient test fails, return the best feasible state reached (clearance at least
  //! d·(1 - clearanceMargin), every cell within feasibleStretch of its length, crossings kept)
  //! instead of throwing; the report says so (converged false, accepted Feasible). Fabric sets it
  //! for a bare --relax on a pattern (RelaxMode::Clear), where the aim is yarns that clear.
  bool acceptFeasible = false;
  double feasibleStretch = 1e-3;  //!< the stitch length held to 0.1 % in a feasible state
  //! An anchor to the start (RepeatEnergy::anchor), for a bare --relax on a chart with tucks or
  //! misses or on moved loops, and the start of the anchor continuation (anchorRelease) of
  //! --relax=physical there: every yarn moved by d everywhere costs this times the start's
  //! bending energy. 0: off.
  double anchor = 0.0;
  //! A shorter radius continuation for a many-cell repeat held by the anchor (a knitout body with
  //! moved loops): the contact of every stage acts out to the final radius d·(1 + activation) at
  //! once (its floor still following the smallest distance reached), and the stages before the
  //! final one stop at the acceptance gradient instead of 100 times below it.
  bool quickContinuation = false;
  //! Anchor continuation: once the anchored relaxation is stationary, lower the anchor by this
  //! factor stage by stage (each stage warm-started from the last), so that the relaxation
  //! follows the local minimum nearest the start down to the unanchored energy. 0: the anchor is
  //! kept as it is.
  double anchorRelease = 0.0;
  //! Below this times options.anchor the anchor goes to 0 for the last stage.
  double anchorReleaseFloor = 1e-4;
  //! Friction coefficient μ of the contacts (0: frictionless, the default). Needs the anchor
  //! continuation (anchor and anchorRelease above 0): its first stage, anchored to the drawn
  //! loops, is the as-knitted state, and from there on every contact pair of that state resists
  //! slip by up to about μ N (Coulomb, N its normal force there, elastic within 0.05·d) while the
  //! anchor is released (RepeatEnergy::friction).
  double friction = 0.0;
  //! Take-down load F per wale (0: none, the default), in units of EI/L² (EI the yarn's flexural
  //! rigidity, L the stitch length: the solver's units, a force of EI/L² per wale does work EI/L
  //! a wale as each course of it lengthens by L). Needs the anchor continuation: its first stage
  //! is then the fabric on the machine, its width held at the start's (the needle pitch) and
  //! every wale pulled along its length by F (RepeatEnergy::takeDown), relaxed to stationary;
  //! the friction's contacts (friction above) are set at that loaded state, so their normal
  //! forces are those the load presses them with; then the load is removed, the width freed, and
  //! the anchor lowered as without it. Measured, no load in the physical range (about 10 to
  //! 1 300 for a 20 tex cotton) makes seed flat or single pique converge at a yarn's μ, and cross
  //! miss no longer converges with it (docs/validation.md section 7): nothing sets it.
  double takeDown = 0.0;
  //! Threads of an energy evaluation (1 or 2): the samples and the contact and crossing-side
  //! pairs are split in two fixed halves and every sum is taken in the same order either way, so
  //! the result does not depend on it, to the bit.
  int threads = 1;
};

//! One stage of the anchor continuation (PhysicalRelaxOptions::anchorRelease), as it ended.
struct AnchorStage {
  double anchor = 0.0;           //!< in units of PhysicalRelaxOptions::anchor
  double repeatWidth = 0.0, courseSpacing = 0.0;  //!< mm
  double thickness = 0.0;        //!< z extent of the centrelines plus d, mm
  double bendingEnergy = 0.0;    //!< EI/L
  double gradientNorm = 0.0, clearance = 0.0, maxStretch = 0.0;
  int iterations = 0;            //!< of this stage
  bool stationary = false;       //!< gradient test passed, clear of d, lengths and crossings kept
  double takeDown = 0.0;         //!< the take-down load on in this stage (EI/L² a wale)
};

//! What a returned relaxation is: a stationary point of the energy (the gradient test passed), or
//! only a feasible state (clear of d, lengths held, crossings kept) with the gradient test failed.
enum class RelaxAcceptance { Stationary, Feasible };

//! What relaxPhysical did. Energies in units of EI/L; lengths in mm.
struct PhysicalRelaxation {
  std::vector<std::vector<CoursePath>> paths;  //!< relaxed, [repeat course][slot], course coords
  double repeatWidth = 0.0;    //!< x period of the repeat: columns · W
  double courseSpacing = 0.0;  //!< C; the repeat's y period is rows · C
  double repeatWidthBefore = 0.0, courseSpacingBefore = 0.0;
  double bendingEnergy = 0.0, contactEnergy = 0.0, lengthEnergy = 0.0;
  double gradientNorm = 0.0;   //!< of the total energy at the end (normalised variables)
  int iterations = 0;          //!< LBFGS iterations over every stage
  int stages = 0;              //!< radius continuation stages
  double seconds = 0.0;        //!< wall time
  bool converged = false;      //!< the gradient test passed (a stationary point)
  //! Stationary when converged; Feasible when acceptFeasible returned a state that clears d,
  //! holds the lengths and keeps the crossings but failed the gradient test.
  RelaxAcceptance accepted = RelaxAcceptance::Stationary;
  double gradientTolerance = 0.0;  //!< the gradient norm a stationary point must be below
  //! PhysicalRelaxOptions::anchor as used: above 0, the stationary point is one of the energy with
  //! the anchor to the start (the yarns cleared near their start), not of the free fabric.
  double anchor = 0.0;
  double yarnDiameter = 0.0;   //!< d the yarns were cleared for
  double stitchLength = 0.0;   //!< L per knit cell
  double clearanceBefore = 0.0;  //!< smallest sampled centreline distance of the start geometry
  double clearance = 0.0;      //!< smallest centreline distance reached (refined on the curves)
  double maxStretch = 0.0;     //!< largest |ℓ_c - L_c| / L_c over the cells
  int crossingCount = 0;       //!< crossings in the xy projection after (linking numbers kept)
  int samplesPerSpan = 0;      //!< contact samples a knot span of the run that gave this result
  int threads = 1;             //!< threads of its energy evaluations (PhysicalRelaxOptions::threads)
  std::vector<AnchorStage> anchorStages;  //!< the anchor continuation's stages, when it ran
  double friction = 0.0;        //!< PhysicalRelaxOptions::friction, μ
  double frictionEnergy = 0.0;  //!< the friction term's at the end (EI/L)
  int frictionPairs = 0;        //!< contact pairs of the as-knitted state that it holds
  //! The held pairs' μN summed (EI/L², μ times the normal forces the friction was set with).
  double frictionForce = 0.0;
  double takeDown = 0.0;        //!< PhysicalRelaxOptions::takeDown, F (EI/L² a wale)
};

//! The shortest stitch length a knit cell of yarn diameter d can have: the head wraps round the
//! two legs of the loop above (a half circle of centreline radius d plus d between them, (π+1)·d),
//! each leg passes over the head of the loop below (2·d each) and the sinker arc wraps round a
//! leg of the loop below (π·d): (2π + 5)·d ≈ 11.3·d. Shorter, the loop cannot close round the
//! yarns it holds.
[[nodiscard]] double shortestStitchLength(double yarnDiameter);

//! Plain jersey's loops jam below this many yarn diameters of stitch length in the physical
//! relaxation: measured, the last d/L that relaxes to a stationary point is 0.0725 (L = 13.8·d,
//! the loop W = 4.1·d wide and C = 2.1·d apart) and at 0.073 the gradient stalls 50 times above
//! its tolerance with the lengths held (docs/validation.md section 7).
inline constexpr double kJerseyJamRatio = 13.75;

//! kJerseyJamRatio·d: relaxPhysical refuses a plain jersey repeat (one knit or purl cell) with a
//! shorter stitch length (InvalidParameterError on stitch_length).
[[nodiscard]] double jammedJerseyStitchLength(double yarnDiameter);

//! Relaxes the repeat of `pattern` built with `loop` (coursePaths) for yarns of diameter
//! `yarnDiameter`. Each knit or purl cell holds `stitchLength` of yarn (empty: the Table I loop's
//! length, loopLength(loop)); tuck, miss and held cells hold their start length scaled by the same
//! factor. Throws InvalidParameterError("stitch_length") when stitchLength is below
//! shortestStitchLength, and NumericalError (with the gradient norm, clearance and stretch
//! reached) when it does not converge or the crossing order changed, unless
//! options.acceptFeasible and a feasible state was reached (then that state, marked Feasible).
//! A plain jersey's run that fails while the curves come closer between contact samples than the
//! samples do (by more than 1 % of d) is run again from the start with twice the samples (at most
//! 8 a span);
//! PhysicalRelaxation::samplesPerSpan says which run gave the result.
//! `moves` (a knitout body's moved loops, its rows and columns the pattern's): the start is the
//! moved-loop geometry (coursePaths with the moves), each moved cell holds its start length scaled
//! like the rest, and the crossing sides pair a loop's legs with the heads that ended on its
//! needle (none for an eyelet's loop). Meant to be anchored (options.anchor): the repeat is the
//! whole body, wrapped.
[[nodiscard]] PhysicalRelaxation relaxPhysical(const StitchPattern& pattern, const LoopParameters& loop,
                                               double yarnDiameter,
                                               std::optional<double> stitchLength = std::nullopt,
                                               const PhysicalRelaxOptions& options = {},
                                               const LoopMoves* moves = nullptr);

//! {"bending_energy", "contact_energy", "length_energy", "gradient_norm", "gradient_tolerance",
//! "iterations", "stages", "seconds", "converged", "accepted" ("stationary" or "feasible"), "anchor",
//! "repeat_width_mm", "course_spacing_mm", "clearance_before_mm",
//! "clearance_mm", "max_stretch", "crossings", "samples_per_span", "stitch_length_mm",
//! "yarn_diameter_mm", "anchor_stages" when the anchor continuation ran, "friction",
//! "friction_energy", "friction_pairs", "friction_force" when friction was on, and "take_down"
//! when the take-down load was}.
[[nodiscard]] nlohmann::json physicalRelaxationToJson(const PhysicalRelaxation& report);

namespace mechanics {

//! The energy of one repeat, exposed for the gradient tests. Variables (normalised by the
//! stitch length L): the control points of every yarn (x, y, z each), then the repeat width and
//! the course spacing.
class RepeatEnergy {
 public:
  //! `start` in mm is divided by `scale` for the variables. `cellTargets[y][c]`: the yarn length
  //! yarn y must hold in its cell c, and `yarnDiameter`, in those units. `moves`: the loops a
  //! knitout body moved (the crossing sides pair each loop's legs with the heads on its needle).
  RepeatEnergy(const std::vector<std::vector<CoursePath>>& start, double scale,
               std::vector<std::vector<double>> cellTargets, double yarnDiameter, int samplesPerSpan,
               const LoopMoves* moves = nullptr);

  [[nodiscard]] Eigen::VectorXd startVariables() const { return start_; }
  [[nodiscard]] int yarnCount() const noexcept { return static_cast<int>(yarns_.size()); }
  [[nodiscard]] int cellCount() const noexcept { return cellCount_; }

  //! Each adds its gradient into g (sized like x) and returns its energy.
  double bending(const Eigen::VectorXd& x, Eigen::VectorXd& g) const;
  //! Barrier b(r) = -κ (1 - s)² ln s, s = (r - floor) / (activation - floor), over pairs closer
  //! than `activation`; +infinity when a pair is at or inside the floor.
  double contact(const Eigen::VectorXd& x, Eigen::VectorXd& g, double floor, double activation,
                 double stiffness) const;
  //! The crossing sides of the stitch graph: at every pair of a leg sample of a knit (purl) and a
  //! sample of the head it is pulled through (every head of a stack moved onto its needle, none
  //! for an eyelet's loop; and the tucks held with it) within `radius` of
  //! each other in the xy projection, k c² max(0, c·radius/2 - σ Δz)² with c = 1 - r²/radius²,
  //! σ = +1 for a knit, -1 for a purl, Δz = z_leg - z_head: zero wherever the legs lie on their
  //! side of the head (docs/patterns.md) at least `radius` from it.
  double side(const Eigen::VectorXd& x, Eigen::VectorXd& g, double radius, double stiffness) const;
  //! The anchor of a bare --relax on a chart with tucks or misses: k Σ w |X(x) - X(reference)|²
  //! over the samples (w their quadrature weights: k |Δ|² a yarn moved by Δ everywhere).
  double anchor(const Eigen::VectorXd& x, Eigen::VectorXd& g, const Eigen::VectorXd& reference,
                double stiffness) const;
  //! Static friction against a reference state: sets its pairs, every contact pair of `x` (within
  //! `activation`, periodic images included) with its separation d0 there and μ times its barrier
  //! force N there (contact()'s with these floor, activation and stiffness); ε = `slip`. mu 0
  //! clears them.
  void stickContacts(const Eigen::VectorXd& x, double floor, double activation, double stiffness,
                     double mu, double slip);
  //! Σ μN (√(|t|² + ε²) - ε) over the pairs of stickContacts, t = Δ - (Δ·n) n the slip, Δ = d - d0
  //! the change of the pair's separation d (the period's change included) and n = d/|d| its
  //! normal now: about μN |t| once a pair slips by more than ε, a force of at most μN
  //! (times n·d0/|d|, 1 for a pair that neither turns nor parts) against the slip, across n.
  double friction(const Eigen::VectorXd& x, Eigen::VectorXd& g) const;
  [[nodiscard]] int frictionPairCount() const noexcept { return static_cast<int>(sticks_.size()); }
  //! Σ μN over the pairs of stickContacts.
  [[nodiscard]] double frictionForce() const noexcept;
  //! The take-down load: -F · n · rows · C, F the force per wale, n the repeat's wales (columns)
  //! and rows · C its length: each wale pulled along its length by F.
  double takeDown(const Eigen::VectorXd& x, Eigen::VectorXd& g, double force) const;
  //! How many leg/head sample pairs the crossing-side term watches.
  [[nodiscard]] int sidePairCount() const noexcept { return static_cast<int>(sides_.size()); }
  //! A head that a loop's legs are pulled through, for pairSides: cell `cell` of yarn `yarn`,
  //! moved by sy repeats in y and, when given, sx in x (else the image nearest the legs).
  struct Parent {
    int yarn = 0, cell = 0, sy = 0;
    std::optional<int> sx;
  };
  //! The crossing sides paired as given instead of by the chart's columns (a two-layer body's
  //! repeat, whose cells are in yarn order and whose parents are one or two courses down on
  //! either bed): parents[y][c] the heads that the legs of yarn y's knit or purl cell c are pulled
  //! through, `up` the direction its loops rise in (+y; a tube's helix turned about z: +x). The
  //! legs and heads are chosen as the constructor chooses them; replaces the pairs it made.
  void pairSides(const std::vector<std::vector<std::vector<Parent>>>& parents, const Eigen::Vector3d& up);
  //! Σ λ_c g_c + μ/2 g_c² over cells (cell order: yarn by yarn).
  double length(const Eigen::VectorXd& x, Eigen::VectorXd& g, const Eigen::VectorXd& multipliers,
                double penalty) const;
  //! Relative length error of every cell.
  [[nodiscard]] Eigen::VectorXd stretch(const Eigen::VectorXd& x) const;
  //! Smallest sampled distance between different stretches, pairs within `cutoff` (else cutoff).
  [[nodiscard]] double sampledClearance(const Eigen::VectorXd& x, double cutoff) const;
  //! The same refined on the curves (Newton on each sampled local minimum below `cutoff`).
  [[nodiscard]] double clearance(const Eigen::VectorXd& x, double cutoff) const;
  //! A crossing of two yarns in the xy projection: yarn `a` at sample position `ua` (sample index
  //! plus fraction) and yarn `b` moved by (sx, sy) repeats at `ub`. `sign` is +1 when a is in
  //! front; `oriented` is sign times the handedness of the two tangents (the knot-theory sign).
  struct Crossing {
    int a = 0, b = 0, sx = 0, sy = 0;
    double ua = 0.0, ub = 0.0;
    int sign = 0, oriented = 0;
  };
  //! Every crossing of the repeat's yarns (each pair once), ordered by (a, b, sx, sy, ua).
  [[nodiscard]] std::vector<Crossing> crossings(const Eigen::VectorXd& x) const;
  //! Twice the linking number per period of every pair of yarn courses (yarn a, yarn b moved by
  //! sy repeats; one course's yarn with itself left out), non-zero entries only.
  [[nodiscard]] static std::map<std::array<int, 3>, int> linking(const std::vector<Crossing>& crossings);
  //! True when the structure's interlacing is kept: the same linking numbers before and after.
  //! Crossings may appear or vanish in pairs (strands sliding over each other); a yarn passing
  //! through another changes a linking number.
  [[nodiscard]] static bool crossingsKept(const std::vector<Crossing>& before,
                                          const std::vector<Crossing>& after);
  //! The stitch graph's leg/head crossings of a single-layer repeat checked at x in the xy
  //! projection (the front view): where the legs of a knit or purl (its cell without the tenth
  //! at each end) cross the head of a loop it is pulled through (the top 0.2126 of an ordinary
  //! loop's height, scaled by the repeat's y extent against `start`'s, as Fabric scales H), they
  //! must lie in front of it for a knit, behind it for a purl (docs/patterns.md). Where the yarns
  //! clear d the side at a crossing is never in doubt. The linking numbers miss a loop slid round
  //! a tuck's head (a compacted single pique). Empty when every crossing is on its side, else a
  //! sentence naming the first loop that is not. Only buildSidePairs' pairs (single layer).
  [[nodiscard]] std::string legsOnTheWrongSide(const Eigen::VectorXd& x, const Eigen::VectorXd& start) const;
  //! The relaxed paths in mm (course coordinates), from x: lengths times `mmPerUnit`.
  [[nodiscard]] std::vector<std::vector<CoursePath>> paths(const Eigen::VectorXd& x,
                                                           double mmPerUnit) const;
  [[nodiscard]] double selfExclusion() const noexcept { return selfExclusion_; }
  //! The contact from a neighbour list kept between evaluations (built out to 1.5 times the
  //! activation distance, rebuilt when the samples or the period have moved far enough to bring
  //! a pair from outside it) instead of a grid search every evaluation: the same pairs, summed in
  //! another order. Off by default.
  void keepNeighbourList(bool on) { near_ = {}; near_.on = on; }
  //! Threads of an evaluation (1 or 2; PhysicalRelaxOptions::threads): the same result either way.
  void setThreads(int threads);
  [[nodiscard]] int threads() const noexcept { return threads_; }

 private:
  struct Basis {
    int yarn = 0, cell = 0;
    std::array<int, 4> control{};  // period indices
    std::array<double, 4> shift{};  // drift multiples of each control point
    std::array<double, 4> b0{}, b1{}, b2{};
    double weight = 0.0;  // quadrature weight in u
    double u = 0.0;       // parameter on the yarn's period
    double arc = 0.0;     // start arc length along the yarn, for the self-exclusion
  };
  struct Yarn {
    int row = 0, slot = 0, offset = 0, controls = 0, first = 0, count = 0, columns = 0;
    double arcPeriod = 0.0;
    std::vector<double> knots;  // period knots
  };
  struct Pair {
    int i, j;
    int sx, sy;
  };
  struct Stick {
    int i, j, sx, sy;
    Eigen::Vector3d d0;
    double muN;
  };
  struct SidePair {
    int a, b;   // leg sample, head sample
    int sy;     // the head's yarn moved by sy repeats in y
    int sigma;  // +1: the leg in front (+z), -1: behind
    int sx = 0;           // the head's x image, where fixedX (pairSides)
    bool fixedX = false;  // else the image nearest the leg
  };
  //! The leg/head pairs of buildSidePairs by cell, for legsOnTheWrongSide: the legs of cell
  //! legCell of yarn legYarn pulled through the head of cell headCell of yarn headYarn, moved
  //! sy repeats in y.
  struct SideGroup {
    int legYarn, legCell, headYarn, headCell, sy, sigma;
  };
  void buildSidePairs(const LoopMoves* moves);
  //! Each yarn's cells' extents along `up` at the sample positions p ([yarn][cell] = {lo, hi}),
  //! and in `height` an ordinary loop's height: the least extent of a knit or purl cell.
  [[nodiscard]] std::vector<std::vector<std::array<double, 2>>> cellExtents(const std::vector<Eigen::Vector3d>& p,
                                                                            const Eigen::Vector3d& up,
                                                                            double& height) const;
  //! A knit's or purl's legs: the samples of cell `cell` of yarn `yarn` without the tenth at each
  //! end (the feet), in order along the yarn.
  [[nodiscard]] std::vector<int> legSamples(int yarn, int cell) const;
  void positions(const Eigen::VectorXd& x, std::vector<Eigen::Vector3d>& p, int order) const;
  void addPoint(Eigen::VectorXd& g, const Basis& b, const std::array<double, 4>& w,
                const Eigen::Vector3d& d) const;
  //! addPoint with the period's two gradient entries held in gw, gc (written back by the caller):
  //! the same operations in the same order, without a round trip through memory for each.
  void addPoint(Eigen::VectorXd& g, double& gw, double& gc, const Basis& b, const std::array<double, 4>& w,
                const Eigen::Vector3d& d, bool zeroth) const;
  //! The samples' positions and derivatives at x and what bending and length need of them,
  //! computed once for all the terms of an evaluation (recomputed when x differs by a bit).
  struct SampleCache {
    Eigen::VectorXd x;
    std::vector<Eigen::Vector3d> p, d1, d2;  // X, X', X'' at every sample
    std::vector<double> speed;               // |X'|
    std::vector<double> bendE;               // bending's terms, and its gradients
    std::vector<Eigen::Vector3d> bendA, bendB;  // in X' and X''
    bool valid = false;
  };
  const SampleCache& samplesAt(const Eigen::VectorXd& x) const;
  //! Runs f(0, n/2) and f(n/2, n) over n items, on two threads when set and n is large enough.
  template <class F>
  void split(size_t n, const F& f) const;
  std::vector<Pair> pairs(const std::vector<Eigen::Vector3d>& p, double wrep, double hrep,
                          double cutoff) const;
  //! The pairs within `cutoff` are among these: a list built out to cutoff plus a skin and kept
  //! until the samples and the period have moved far enough to bring a pair from outside it.
  const std::vector<Pair>& nearPairs(const std::vector<Eigen::Vector3d>& p, double wrep, double hrep,
                                     double cutoff) const;
  [[nodiscard]] std::array<Eigen::Vector3d, 3> curvePoint(const Eigen::VectorXd& x, int yarn,
                                                          double u) const;

  std::vector<Yarn> yarns_;
  std::vector<CoursePath> startPaths_;  // one per yarn
  std::vector<Basis> samples_;
  std::vector<SidePair> sides_;
  std::vector<SideGroup> sideGroups_;
  std::vector<Stick> sticks_;
  double slip_ = 0.0;
  std::vector<std::vector<double>> targets_;
  Eigen::VectorXd start_;
  int rows_ = 1, cellCount_ = 0, wIndex_ = 0, cIndex_ = 0;
  double scale_ = 1.0, diameter_ = 0.0, selfExclusion_ = 0.0;
  // The contact's neighbour list (a cache: the energy is the same with or without it; not safe
  // to share one RepeatEnergy between threads).
  struct NeighbourList {
    std::vector<Eigen::Vector3d> at;  // the samples when it was built
    double wrep = 0.0, hrep = 0.0, cutoff = -1.0, skin = 0.0;
    double kx = 0.0, ky = 0.0;  // the largest image multiples a pair within reach can have
    std::vector<Pair> pairs;
    bool on = false;
  };
  mutable NeighbourList near_;
  mutable SampleCache cache_;
  struct Reference {  // the anchor's reference positions
    Eigen::VectorXd x;
    std::vector<Eigen::Vector3d> p;
  };
  mutable Reference reference_;
  // Per-pair terms of contact() and side(), computed (in parallel) before they are summed in order.
  struct PairTerm {
    Eigen::Vector3d n;
    double e = 0.0, sx = 0.0;
    int state = 0;  // 0: none, 1: a term, 2: inside the floor (contact: +infinity)
  };
  mutable std::vector<PairTerm> terms_;
  int threads_ = 1;
  struct Worker;
  // The second thread, started by the first split; a copy of the energy shares it, so copies are
  // evaluated on one thread at a time, as the caches above require anyway.
  mutable std::shared_ptr<Worker> worker_;
};

}  // namespace mechanics
}  // namespace knitsim
