// Pantograph–catenary dynamic run on one process: the initialised catenary (FE, Newmark) and the
// pantographs advanced together, step by step, through the contact interface. The run is assembled
// from the parts of docs/architecture.md and driven by the one time loop of sim/time_loop.hpp:
//   the FE subsystem        models/catenary_subsystem.hpp (Newmark, slack droppers, influence columns)
//   the pantographs         models/pantograph_side.hpp (lumped, solved with the catenary; or an MB
//                           subsystem of the co-simulation, cosim::MbSubsystem, that leads each step)
//   their coupling          models/pantograph_wire_coupling.hpp (the contact, on the FE side, §8.1.1)
//   the recorders           models/recorders.hpp
//
// One time step (thesis §5.3, Fig. 5.16, and §13.3.2):
//   1. Newmark predictor of the catenary; a co-simulated MB side integrates to the end of the step;
//   2. repeat until converged:
//        each pantograph takes its trial step under the current estimate of its contact load;
//        the contact model evaluates, on the current catenary trial state, the penetration and
//        the contact force of each strip (Eq. 7.1–7.10);
//        the slack-dropper compensating forces are evaluated on the same trial state (Eq. 5.10);
//        the catenary trial solve with these forces (one solve with the factorised matrix);
//      convergence: between two iterations the displacement changes by less than the stated
//      tolerance (default 1e-9 m) at every DOF a nonlinear force acts on or reads (the droppers'
//      and the contact elements' DOFs); the forces are exact low-rank corrections of one base
//      solve (models/influence.hpp), so no extra full solve is needed per iteration;
//   3. commit, record.
//
// Several contact wires (CatenaryModel::contact_wires, e.g. the two sections of an overlap span,
// thesis §13.5): see models/pantograph_wire_coupling.hpp. A wire that leaves the strip's usable
// length sideways while in contact is an event (RunResult::events); the run goes on while another
// wire is over the strip, and stops (incomplete) when none is.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/case.hpp"
#include "core/channels.hpp"
#include "core/records.hpp"
#include "cosim/protocol.hpp"
#include "models/catenary.hpp"
#include "models/catenary_subsystem.hpp"
#include "sim/run_control.hpp"

namespace railcosim::models {

using railcosim::CatenaryRecord;
using railcosim::ContactEvent;
using railcosim::PantographRecord;
using railcosim::SupportRecord;

// The droppers' local frequency between their clamps (docs/modal-solver.md, "Why the benchmark
// catenary converges slowly"): a dropper of axial stiffness k (its bar's EA/L in the built model)
// between the lumped clamp masses m_cw (contact wire) and m_mw (messenger) is an oscillator of
// f_d = (1/2π) √(k (1/m_cw + 1/m_mw)). Over the catenary's droppers (CatenaryModel::dropper_bars).
// defined = false (frequencies 0) when the catenary has no droppers or a claw_mass is 0: then no
// clamp is a lumped mass and the dropper's stretching is carried by the wires' own mass, which
// this oscillator does not describe.
struct DropperClampFrequencies {
    std::size_t droppers = 0;
    double k_min_N_per_m = 0.0, k_max_N_per_m = 0.0;
    double f_min_hz = 0.0, f_max_hz = 0.0;
    bool defined = false;
};
// The default cut-off's terms (default_modal_cutoff_terms, below).
inline constexpr double kModalCutoffMargin = 2.0;
struct ModalCutoffTerms {
    double filter_term_hz = 0.0;   // f_filter · max(margin / (1 − V/c), 5.5), unrounded
    double doppler_hz = 0.0;       // f_filter · margin / (1 − V/c), unrounded
    double floor_hz = 0.0;         // 5.5 · f_filter
    DropperClampFrequencies dropper;  // f_d,max: dropper.f_max_hz (0 when not defined)
    double cutoff_hz = 0.0;        // the rule's result, whole Hz
};

struct RunStats {
    long steps = 0;
    long solves = 0;                 // solves with the factorised effective matrix (incl. columns)
    long influence_columns = 0;      // of which: low-rank correction columns
    long unconverged_steps = 0;      // steps that reached max_iterations (accepted; reported)
    int max_iterations_used = 0;
    double wall_s = 0.0, simulated_s = 0.0, initialisation_s = 0.0;
    double dt_s = 0.0;
    int dofs = 0;
    // Co-simulated in this process: the MB side's CVODE counters, summed over the pantographs.
    long mb_steps = 0, mb_rhs_evals = 0, mb_jac_evals = 0, mb_projections = 0;
    // With SimulationConfig::verify_low_rank: the largest max|a − a_full| / max|a_full| over the
    // steps, a_full the acceleration of a full re-solve with the step's nonlinear forces.
    double low_rank_error = 0.0;
    ModalInfo modal;                 // with simulation.solver: modal (modes, cut-off, time, cache)
    bool modal_cutoff_from_case = false;  // simulation.modal_cutoff given; else the default rule set it
    ModalCutoffTerms modal_rule;          // the default rule's terms (computed whether or not it set the cut-off)
    // Paced to the wall clock (RunControls::realtime, `railcosim run --realtime`): its step counts.
    bool realtime = false;
    sim::RealtimeStats realtime_stats;
};

struct RunResult {
    std::vector<PantographRecord> pantographs;
    std::vector<ContactEvent> events;     // in time order ("left_strip": core/records.hpp)
    std::vector<SupportRecord> supports;  // all contact-wire supports of the model
    // Every channel of the run (docs/results-format.md), as the parts declared and the recorder
    // sampled them; pantographs and supports above are typed copies of some of them for the
    // assessment, and models::catenary_record (models/recorders.hpp) reads the catenary frames.
    ChannelSet channels;
    RunStats stats;
    // The pantograph channels hold every time step; the outputs (CSV, results.h5) keep every
    // output_every-th sample of them (ChannelSet::keep_every(1, output_every)),
    // output.sample_interval rounded to whole steps.
    long output_every = 1;
    bool complete = false;
    std::string stop_reason;             // empty if complete
    int interrupted_by = 0;              // signal number if stopped by SIGINT/SIGTERM
};

// Keeps every `every`-th sample (the first included) of each of a pantograph record's channels,
// or of one series sampled like them (a filtered force): the output rate, applied after the
// assessment, which uses every step (RunResult::output_every).
void keep_output_samples(PantographRecord& rec, long every);

DropperClampFrequencies dropper_clamp_frequencies(const Case& c, const CatenaryModel& cat);

// The modal solver's cut-off when the case gives none (simulation.modal_cutoff = 0), Hz
// (docs/modal-solver.md, "Default cut-off"):
//   f_cut = ⌈max(f_filter · max(kModalCutoffMargin / (1 − V/c), 5.5), f_d,max)⌉,
// c the contact wire's wave speed, f_d,max the stiffest dropper's clamp frequency
// (dropper_clamp_frequencies). The filter term: margin 2 from the accuracy study (EN 50318 at
// 300 km/h: the margin 1, 63.4 Hz, leaves Fmin 20 % and Fm − 3σ 12 % off; 80 Hz still 4 %; 127 Hz
// within 1 %); its floor 5.5 · f_filter (110 Hz) from the cut-off sweep at 250 km/h (94 Hz: 2.17 %).
// The dropper term (2026-12-25): the benchmark catenary misses 1 % below its droppers' clamp
// frequencies (116 Hz: 5.6 %; 276 Hz: 0.37 %). Whole hertz: the modes (and their cache key) do not
// change with the last bits of V or c.
ModalCutoffTerms default_modal_cutoff_terms(const Case& c, const CatenaryModel& cat);
double default_modal_cutoff_hz(const Case& c, const CatenaryModel& cat);
void keep_output_samples(std::vector<double>& series, long every);

// Progress callback: (simulated distance of the first pantograph from its start, total distance).
using ProgressFn = std::function<void(double done_m, double total_m)>;

// How the run is driven (not case keys). `realtime` paces it to the wall clock
// (sim::WallClockPacer; `railcosim run --realtime`): the results are the unpaced run's bit for bit.
// `modal_basis_cutoff_hz` (studies of the cut-off, 0 = off): with the modal solver, the modes are
// computed (or read from the cache) up to this higher cut-off and those below the case's cut-off
// kept, so that a sweep over cut-offs shares one cached basis (a higher cut-off's modes contain
// the lower's). The kept modes agree with a basis computed at the case's cut-off to the Lanczos
// tolerance, not to the bit (other windows).
struct RunControls {
    bool realtime = false;
    double modal_basis_cutoff_hz = 0.0;
};

// Default time step when the case gives none, chosen from the convergence study in
// docs/convergence.md.
double default_time_step(const Case& c);
// The FE time step of a run: simulation.time_step, or the default when it is 0.
double time_step(const Case& c);

// Monolithic: the lumped pantographs solved together with the catenary (the reference solution).
// `cat` is normally build_catenary's; a model assembled by hand (tests) needs fe, contact_wires,
// cw_support_nodes with cw_support_s (one track position per node) and support_s (the start
// positions must lie between the first and last support), and last_span_end_s unless the case gives simulation.end_position. The lumped
// pantographs start from equilibrium_head_height(c, ·), i.e. c.catenary's contact-wire height.
RunResult run_pantograph_catenary(const Case& c, const geometry::TrackGeometry& track, const CatenaryModel& cat,
                                  const ProgressFn& progress = {}, RunControls controls = {});
// Co-simulated: the pantographs live on an MB subsystem (in this process or a proxy for another),
// driven by the protocol of cosim/protocol.hpp; everything else is the same run.
RunResult run_pantograph_catenary(const Case& c, const geometry::TrackGeometry& track, const CatenaryModel& cat,
                                  cosim::MbSubsystem& mb, const ProgressFn& progress = {}, RunControls controls = {});

// Strip height above the base at which pantograph pc is in equilibrium with a contact force equal
// to its static uplift, the contact wire at its design height (the penetration of the contact law
// included).
double equilibrium_head_height(const Case& c, const PantographConfig& pc);

}  // namespace railcosim::models
