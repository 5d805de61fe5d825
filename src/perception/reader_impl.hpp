#pragma once
// Internal: constructors of the per-format readers and the shared '% ' header parser.
#include "imacatch/perception/event_reader.hpp"

#include <istream>
#include <memory>
#include <string>
#include <string_view>

namespace imacatch::perception::detail {

// Parses the '% key value' lines at the start of `head`; fills width/height (from "% format
// ...;width=;height=", "% geometry WxH", "% Width/Height", or the Prophesee plugin name) and
// header_bytes. Returns the lower-cased header text (for format detection).
std::string parse_percent_header(std::string_view head, StreamInfo& info);

std::unique_ptr<EventReader> make_evt2_reader(std::unique_ptr<std::istream> in, const std::string& source, StreamInfo info);
std::unique_ptr<EventReader> make_evt3_reader(std::unique_ptr<std::istream> in, const std::string& source, StreamInfo info);
std::unique_ptr<EventReader> make_dat_reader(std::unique_ptr<std::istream> in, const std::string& source, StreamInfo info);
std::unique_ptr<EventReader> make_yarp_reader(std::unique_ptr<std::istream> in, const std::string& source, StreamInfo info);
std::unique_ptr<EventReader> make_text_reader(std::unique_ptr<std::istream> in, const std::string& source, StreamInfo info);

}  // namespace imacatch::perception::detail
