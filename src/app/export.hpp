// `railcosim export DIR --channels a,b,...`: selected channels of DIR/results.h5 as CSV.
#pragma once

#include <string>
#include <vector>

namespace railcosim::app {

// Splits "a,b, c" into channel names (spaces around names ignored, empty names dropped).
std::vector<std::string> split_channels(const std::string& list);

// The CSV text of the channels: header "name [unit], ...", one row per sample, shortest
// round-trip numbers. Channels are 1-D datasets of results.h5 by path ("pantographs/<name>/time",
// "supports/max_uplift") or column k of a 2-D dataset ("catenary/support_uplift/<k>").
// Throws InputError (naming the file) if DIR/results.h5 is missing or unreadable, a channel does
// not exist (the message lists the available channels) or the channels differ in length.
std::string export_csv(const std::string& dir, const std::vector<std::string>& channels);

// As export_csv; writes `out_path` atomically, or stdout if it is empty. Throws
// std::runtime_error if the output cannot be written.
void export_channels(const std::string& dir, const std::vector<std::string>& channels, const std::string& out_path);

}  // namespace railcosim::app
