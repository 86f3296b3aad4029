// Frame-log speed per format (docs/logs.md): reading and writing the shipped 60 s drive
// (tests/hilemu/data/drive_60s.log, 18001 frames) ten times over in memory, as frames per second,
// for candump, Vector ASC and Vector BLF, and the conversions `hilemu log convert` does
// (goal: >= 1 M frames/s for BLF).
//
//   BM_Read/<format>        read every frame of the drive in that format (parse, and for BLF inflate)
//   BM_Write/<format>       write the drive's frames in that format (format, and for BLF deflate)
//   BM_Convert/<from>_<to>  read one format and write another, as `hilemu log convert`

#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <fstream>
#include <sstream>
#include <vector>

#include "can/frame_log_formats.hpp"

namespace {

using namespace hilemu::can;

constexpr int repeats = 10;

const std::vector<FrameLogEntry>& drive_entries() {
  static const std::vector<FrameLogEntry> entries = [] {
    const auto reader =
        open_frame_log_reader(std::filesystem::path(HILEMU_SOURCE_DIR) / "tests/hilemu/data/drive_60s.log");
    std::vector<FrameLogEntry> read;
    FrameLogRecord record;
    while (reader->next_frame(record)) read.push_back(record.entry);
    // Ten drives one after the other (times shifted by 60 s each), so that a file is 180 010 frames.
    std::vector<FrameLogEntry> all;
    for (int repeat = 0; repeat < repeats; ++repeat) {
      for (FrameLogEntry entry : read) {
        entry.timed_frame.time += std::chrono::seconds(60) * repeat;
        all.push_back(entry);
      }
    }
    return all;
  }();
  return entries;
}

std::string written(std::string_view format) {
  std::ostringstream output;
  const auto writer = open_frame_log_writer(output, "bench", format);
  for (const FrameLogEntry& entry : drive_entries()) writer->write(entry);
  writer->close();
  return std::move(output).str();
}

const std::string& drive_in(std::string_view format) {
  static std::map<std::string, std::string, std::less<>> files;
  auto found = files.find(format);
  if (found == files.end()) found = files.emplace(std::string(format), written(format)).first;
  return found->second;
}

void count_frames(benchmark::State& state, std::size_t bytes) {
  const auto frames = static_cast<double>(drive_entries().size());
  state.counters["frames_per_s"] =
      benchmark::Counter(frames * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["bytes_per_frame"] = static_cast<double>(bytes) / frames;
}

void BM_Read(benchmark::State& state, std::string_view format) {
  const std::string& bytes = drive_in(format);
  for (auto _ : state) {
    std::istringstream input(bytes);
    const auto reader = open_frame_log_reader(input, "bench", {}, format);
    FrameLogRecord record;
    std::size_t frames = 0;
    while (reader->next_frame(record)) ++frames;
    benchmark::DoNotOptimize(frames);
  }
  count_frames(state, bytes.size());
}

void BM_Write(benchmark::State& state, std::string_view format) {
  std::size_t size = 0;
  for (auto _ : state) {
    const std::string bytes = written(format);
    size = bytes.size();
    benchmark::DoNotOptimize(bytes.data());
  }
  count_frames(state, size);
}

void BM_Convert(benchmark::State& state, std::string_view from, std::string_view to) {
  const std::string& bytes = drive_in(from);
  for (auto _ : state) {
    std::istringstream input(bytes);
    const auto reader = open_frame_log_reader(input, "bench", {}, from);
    std::ostringstream output;
    const auto writer = open_frame_log_writer(output, "bench", to);
    FrameLogRecord record;
    while (reader->next_frame(record)) writer->write(record.entry);
    writer->close();
    benchmark::DoNotOptimize(output.tellp());
  }
  count_frames(state, bytes.size());
}

BENCHMARK_CAPTURE(BM_Read, candump, "candump")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Read, asc, "asc")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Read, blf, "blf")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Write, candump, "candump")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Write, asc, "asc")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Write, blf, "blf")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Convert, candump_blf, "candump", "blf")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Convert, blf_candump, "blf", "candump")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Convert, blf_blf, "blf", "blf")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Convert, asc_blf, "asc", "blf")->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
