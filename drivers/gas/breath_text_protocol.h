// The delimited breath-by-breath text protocol (registered as "breath-csv"): what
// analysers stream when set to export breath-by-breath data over a serial line, and the
// template for other protocols (protocol.h).
//
// Stream: a header line naming the columns, then one line per breath. Delimiter: comma,
// semicolon or tab, taken from the header (the most frequent of the three). Column names
// as in COSMED's breath-by-breath export (matched without regard to case):
//   t (s, or h:mm:ss / m:ss), VO2 and VCO2 (ml/min), HR (bpm), Rf (breaths/min), VT (l),
//   VE (l/min), FeO2 and FeCO2 (%), R (RER; also RQ, RER)
// Other columns are ignored; the header must name t and VO2 or VCO2. With a semicolon or
// tab delimiter a decimal comma is accepted ("1234,5"). COSMED's own real-time protocol
// is not public: this is the export layout, which COSMED, CORTEX and others can stream.
//
// Robustness (each case is a ProtocolEvent::dropped with its reason, and counted):
//   before any header, data lines are dropped ("no header yet") unless the column map is
//   positional; a line with a different number of fields than the header; a field that is
//   not a number; a missing or unreadable t. A later header replaces the earlier one (an
//   analyser restarting its test). Empty cells are absent channels, not zeros. Values
//   outside kBreathRanges and a t that goes backwards are flagged, not dropped.
#pragma once

#include <string>

#include "drivers/gas/protocol.h"

namespace physiod::drivers::gas {

ProtocolCreated make_breath_text_protocol(const ProtocolOptions& options);

// The inverse, for simulators and recorded test streams: a header and a breath line in
// this protocol (comma delimited, COSMED names, t in seconds, absent channels empty).
std::string format_breath_header();
std::string format_breath_line(const signal::BreathRecord& b);

}  // namespace physiod::drivers::gas
