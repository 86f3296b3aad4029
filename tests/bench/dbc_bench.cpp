// DBC library throughput on real databases from ../shared/dbc (issue 2 goals: decode >= 100 M
// signals/s with the id lookup included, encode well above 1.9 M frames/s, loading the Honda file
// well under 1 ms). Frames are random payloads of every message, visited in a shuffled order so
// that the id lookup and the branch predictor see a bus-like mix.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "dbc/parser.hpp"
#include "tests/dbc/chained_multiplex_dbc.hpp"

namespace {

using namespace hilemu;
using namespace hilemu::dbc;

const char* const databases[] = {
    "opendbc_generated/honda_civic_hatchback_ex_2017_can_generated.dbc",
    "opendbc_generated/toyota_nodsu_pt_generated.dbc",
    "opendbc_generated/hyundai_canfd_generated.dbc",  // CAN FD, up to 32-byte payloads
    "opendbc/vw_mqb.dbc",                             // multiplexed messages
};

std::filesystem::path corpus_path(const char* name) { return std::filesystem::path(HILEMU_SHARED_DIR) / "dbc" / name; }

std::optional<std::string> read_text(const std::filesystem::path& path) {
  std::ifstream stream(path, std::ios::binary);
  if (!stream) return std::nullopt;
  std::ostringstream text;
  text << stream.rdbuf();
  return text.str();
}

struct Workload {
  std::optional<Database> database;
  std::vector<Frame> frames;                       // decode input
  std::vector<const Message*> encode_messages;     // encode input ...
  std::vector<std::vector<double>> encode_values;  // ... one value per signal, all in range
  std::size_t signals_per_pass = 0;                // valid signals when decoding `frames` once
};

Workload make_workload(const char* name) {
  Workload workload;
  LoadResult result = load_file(corpus_path(name));
  if (!result.ok()) return workload;
  workload.database = std::move(result.database);
  const Database& database = *workload.database;
  std::mt19937_64 random(20261213);
  for (const Message& message : database.messages()) {
    if (!message.has_frame_id() || message.signals().empty() || message.length() == 0 || message.length() > 64)
      continue;
    for (int copy = 0; copy < 16; ++copy) {
      Frame frame = message.empty_frame();
      for (std::size_t i = 0; i < frame.length; ++i) frame.data[i] = static_cast<std::uint8_t>(random());
      workload.frames.push_back(frame);
    }
  }
  std::shuffle(workload.frames.begin(), workload.frames.end(), random);

  std::vector<double> values(database.max_signal_count());
  std::vector<SignalState> states(database.max_signal_count());
  for (const Frame& frame : workload.frames) {
    workload.signals_per_pass += database.decode(frame, values, states).valid_signals;
  }
  // Encode inputs: physical values the range check accepts (a decoded value, else a range end).
  for (const Frame& frame : workload.frames) {
    const Message* message = database.find_message(frame);
    database.decode(frame, values, states);
    std::vector<double> chosen(message->signals().size());
    bool usable = true;
    for (std::size_t i = 0; i < chosen.size() && usable; ++i) {
      const Signal& signal = message->signals()[i];
      usable = false;
      for (const double candidate : {values[i], signal.minimum(), signal.maximum(), signal.offset()}) {
        std::uint64_t raw = 0;
        if (signal.physical_to_raw(candidate, raw) == EncodeStatus::ok) {
          chosen[i] = candidate;
          usable = true;
          break;
        }
      }
      if (!signal.fits_in(message->length())) usable = true;  // never encoded; value irrelevant
    }
    Frame check;
    if (!usable || !message->encode(chosen, check)) continue;
    workload.encode_messages.push_back(message);
    workload.encode_values.push_back(std::move(chosen));
  }
  return workload;
}

const Workload& workload(const char* name) {
  static std::vector<std::pair<const char*, Workload>> cache;
  for (auto& [key, value] : cache) {
    if (key == name) return value;
  }
  cache.emplace_back(name, make_workload(name));
  return cache.back().second;
}

void BM_Load(benchmark::State& state, const char* name) {
  const auto text = read_text(corpus_path(name));
  if (!text) {
    state.SkipWithError("../shared/dbc is not available");
    return;
  }
  for (auto _ : state) {
    LoadResult result = parse(*text, name);
    benchmark::DoNotOptimize(result);
  }
  state.counters["bytes"] = static_cast<double>(text->size());
  state.counters["loads/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_LoadFile(benchmark::State& state, const char* name) {
  if (!std::filesystem::exists(corpus_path(name))) {
    state.SkipWithError("../shared/dbc is not available");
    return;
  }
  for (auto _ : state) {
    LoadResult result = load_file(corpus_path(name));
    benchmark::DoNotOptimize(result);
  }
  state.counters["loads/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// Load time of one message whose signals form a multiplexer chain as long as the file (issue 10):
// the time per signal must stay flat from 1000 to 5000 signals (it grew with n^3 before).
void BM_LoadChainedMultiplexing(benchmark::State& state) {
  const auto signals = static_cast<std::size_t>(state.range(0));
  const std::string text = test::chained_multiplex_dbc(signals);
  for (auto _ : state) {
    LoadResult result = parse(text, "chained.dbc");
    benchmark::DoNotOptimize(result);
  }
  state.counters["bytes"] = static_cast<double>(text.size());
  state.counters["s/signal"] = benchmark::Counter(
      static_cast<double>(signals), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// Id lookup + decode of every signal, into storage allocated once.
void BM_Decode(benchmark::State& state, const char* name) {
  const Workload& work = workload(name);
  if (!work.database) {
    state.SkipWithError("../shared/dbc is not available");
    return;
  }
  const Database& database = *work.database;
  std::vector<double> values(database.max_signal_count());
  std::vector<SignalState> states(database.max_signal_count());
  std::size_t valid = 0;
  for (auto _ : state) {
    for (const Frame& frame : work.frames) {
      valid += database.decode(frame, values, states).valid_signals;
    }
    benchmark::DoNotOptimize(values.data());
    benchmark::ClobberMemory();
  }
  const auto passes = static_cast<double>(state.iterations());
  state.counters["frames/s"] =
      benchmark::Counter(passes * static_cast<double>(work.frames.size()), benchmark::Counter::kIsRate);
  state.counters["signals/s"] = benchmark::Counter(static_cast<double>(valid), benchmark::Counter::kIsRate);
  state.counters["signals/frame"] =
      static_cast<double>(work.signals_per_pass) / static_cast<double>(work.frames.size());
}

// Physical values -> payload with the range check on.
void BM_Encode(benchmark::State& state, const char* name) {
  const Workload& work = workload(name);
  if (!work.database) {
    state.SkipWithError("../shared/dbc is not available");
    return;
  }
  std::size_t signals = 0;
  for (const auto& values : work.encode_values) signals += values.size();
  Frame frame;
  std::size_t failures = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < work.encode_messages.size(); ++i) {
      failures += !work.encode_messages[i]->encode(work.encode_values[i], frame);
      benchmark::DoNotOptimize(frame);
    }
  }
  if (failures != 0) state.SkipWithError("an encode failed");
  const auto passes = static_cast<double>(state.iterations());
  state.counters["frames/s"] =
      benchmark::Counter(passes * static_cast<double>(work.encode_messages.size()), benchmark::Counter::kIsRate);
  state.counters["signals/s"] = benchmark::Counter(passes * static_cast<double>(signals), benchmark::Counter::kIsRate);
}

void register_all() {
  for (const char* name : databases) {
    const std::string label = std::filesystem::path(name).stem().string();
    benchmark::RegisterBenchmark(("load/" + label).c_str(), BM_Load, name)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("load_file/" + label).c_str(), BM_LoadFile, name)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("decode/" + label).c_str(), BM_Decode, name)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("encode/" + label).c_str(), BM_Encode, name)->Unit(benchmark::kMicrosecond);
  }
  benchmark::RegisterBenchmark("load/chained_multiplexing", BM_LoadChainedMultiplexing)
      ->Arg(1000)
      ->Arg(3000)
      ->Arg(5000)
      ->Unit(benchmark::kMillisecond);
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
