// The pantograph–catenary pipeline behind `railcosim check|run|validate`: case -> track ->
// catenary (built and initialised) -> run -> assessment -> summary (DESIGN.md §1).
#pragma once

#include <memory>
#include <string>

#include "core/case.hpp"
#include "geometry/track.hpp"
#include "io/summary.hpp"
#include "models/catenary.hpp"
#include "models/simulation.hpp"

namespace railcosim::app {

struct Prepared {
    Case kase;
    std::unique_ptr<geometry::TrackGeometry> track;
    models::CatenaryModel catenary;
};

Prepared prepare(const std::string& case_path);
std::unique_ptr<geometry::TrackGeometry> make_track(const Case& c);

// Analysis window [from, to] in track position, from the case (spans or distance).
std::pair<double, double> analysis_window(const Case& c, const models::CatenaryModel& cat);

// Filters, windows and assesses every pantograph of a run (EN 50367, thesis §11.2.5).
io::Summary assess(const Prepared& p, const models::RunResult& r);
// The filtered contact force of one pantograph over the whole record.
std::vector<double> filtered_force(const Case& c, const models::RunResult& r, std::size_t pantograph);

// Human-readable model summary printed by `railcosim check`.
std::string model_summary(const Prepared& p);
std::string statistics_table(const io::Summary& s);

// Runs a case and writes DIR/summary.json and the contact force CSVs. Returns the summary.
io::Summary run_case(const std::string& case_path, const std::string& out_dir, bool quiet);

}  // namespace railcosim::app
