#include "hil/mapping/output_pages.hpp"

#include <algorithm>

#include <fmt/format.h>

namespace hilemu::hil::mapping {

bool build_pages(Diagnostics& diagnostics, const dbc::Message& message, std::vector<OutputSignalMapping> signals,
                 OutputMapping& output, const toml::source_region& where, const std::string& context) {
  std::optional<std::uint32_t> multiplexer;
  for (std::uint32_t index = 0; index < message.signals().size(); ++index) {
    const dbc::Signal& signal = message.signals()[index];
    if (!signal.is_multiplexer()) continue;
    if (multiplexer || signal.is_multiplexed()) {
      diagnostics.error(where, context, "extended (nested) multiplexing is not supported for sent messages");
      return false;
    }
    multiplexer = index;
  }
  std::vector<std::optional<std::uint64_t>> pages;
  if (!multiplexer) {
    pages.emplace_back();
  } else {
    for (const OutputSignalMapping& mapped : signals) {
      if (!mapped.signal->is_multiplexed()) continue;
      const std::uint64_t value = mapped.signal->multiplexer_values().front().first;
      if (std::find(pages.begin(), pages.end(), std::optional<std::uint64_t>(value)) == pages.end())
        pages.emplace_back(value);
    }
    std::sort(pages.begin(), pages.end());
    if (pages.empty()) pages.emplace_back(message.signals()[*multiplexer].start_raw());
  }
  for (const auto& page_value : pages) {
    OutputPage page;
    page.multiplexer_raw = page_value;
    std::vector<std::optional<double>> values(message.signals().size());
    if (page_value) values[*multiplexer] = message.signals()[*multiplexer].raw_to_physical(*page_value);
    page.template_frame = message.empty_frame();
    dbc::EncodeOptions options;
    options.check_range = false;
    const auto encoded = message.encode(values, page.template_frame, options);
    if (!encoded) {
      diagnostics.error(where, context,
                        fmt::format("cannot build the frame template: signal '{}': {}",
                                    message.signals()[encoded.signal_index].name(), dbc::to_string(encoded.status)));
      return false;
    }
    for (const OutputSignalMapping& mapped : signals) {
      if (!mapped.signal->is_multiplexed() || (page_value && mapped.signal->selected_by(*page_value))) {
        page.signals.push_back(mapped);
      }
    }
    output.pages.push_back(std::move(page));
  }
  return true;
}

}  // namespace hilemu::hil::mapping
