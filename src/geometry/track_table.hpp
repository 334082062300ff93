// Track table (curvature, cant, elevation against arc length; thesis ch. 4 §4.1) from a CSV side
// file, for CurvedTrack(table, ...).
//
// Format (docs/geometry.md §2): comma-separated, one header row naming the columns, then one row
// per sample. Blank lines and lines whose first non-blank character is '#' are ignored anywhere.
// Columns, in any order, by header name (each at most once, no others):
//   s_m            arc length along the centreline [m], strictly increasing             required
//   curvature_1pm  horizontal curvature κ [1/m], + turning left                          one of
//   radius_m       signed radius [m], + turning left; 0 or an empty cell: straight       these two
//   cant_rad       cant angle φ [rad], right-handed about ξ (> 0: left rail higher)      one of
//   cross_level_m  cross level h [m], > 0 when the left rail is higher; φ = asin(h/g)   these two
//   elevation_m    elevation of the centreline z [m]                                     optional (0)
// The elevation enters CurvedTrack only through its differences (dz/ds): the centreline starts at
// CurvedTrack's origin_W, so pass origin_W.z() = table.front().z_m for absolute levels.
// Every cell is a finite decimal number (locale-independent; a leading '+' is allowed). Cells are
// trimmed of blanks and a trailing '\r' is dropped (CRLF files read the same).
#pragma once

#include "geometry/curved_track.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace railcosim::geometry {

// Reads the file at `path`. gauge_m is the base of the cross level (the distance between the two
// rails' contact points that h is measured over: 1.5 m for standard gauge in EN 13848-1; it is
// only used with a cross_level_m column). Every error in the file — missing or unreadable file,
// unknown, duplicate, missing or conflicting column, a row with too few or too many cells, a cell
// that is not a finite number, s not strictly increasing, |h| ≥ gauge_m, fewer than 2 rows —
// throws railcosim::InputError(path, line, "column N (name)", what), so the message reads
// "path:line: column N (name): what". gauge_m ≤ 0 (a caller's bug) throws std::invalid_argument.
std::vector<TrackSample> read_track_table_csv(const std::string& path, double gauge_m);

// The same on text already in memory; file_name is only used in the messages.
std::vector<TrackSample> parse_track_table_csv(std::string_view text, const std::string& file_name, double gauge_m);

}  // namespace railcosim::geometry
