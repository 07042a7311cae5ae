// The table of analyser protocols (see protocol.h for how to add one).
#include "drivers/gas/breath_text_protocol.h"
#include "drivers/gas/protocol.h"

namespace physiod::drivers::gas {

namespace {

constexpr ProtocolInfo kProtocols[] = {
    {"breath-csv", "delimited breath-by-breath text, one header line (COSMED export names), one line per breath",
     make_breath_text_protocol},
};

}  // namespace

std::span<const ProtocolInfo> protocols() { return kProtocols; }

ProtocolCreated make_protocol(std::string_view name, const ProtocolOptions& options) {
  for (const ProtocolInfo& p : kProtocols)
    if (p.name == name) return p.make(options);
  std::string known;
  for (const ProtocolInfo& p : kProtocols) known += (known.empty() ? "" : ", ") + std::string(p.name);
  return {nullptr, "unknown protocol '" + std::string(name) + "' (known: " + known + ")"};
}

}  // namespace physiod::drivers::gas
