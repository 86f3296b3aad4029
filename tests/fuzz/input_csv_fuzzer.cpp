// libFuzzer target: any bytes as a CSV of model inputs (`hilemu scenario inputs --file drive.csv`,
// docs/manoeuvres.md). A file that does not read must be refused with an InputCsvError (located);
// one that reads must give as many samples as its first pass counted, at times strictly increasing
// from >= 0 up to the span limit and ending at end_time, every number finite; written back with
// write_input_csv, read and written again it must give the same bytes, and a bicycle car must drive its first second.
// A crash, an abort, undefined behaviour or any other exception is a finding.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

#include "emulator/manoeuvres/inputs_run.hpp"
#include "emulator/parameter_loader.hpp"
#include "emulator/vehicle.hpp"
#include "hil/replay/input_csv.hpp"

using namespace hilemu;

namespace {

void check(bool condition) {
  if (!condition) std::abort();
}

bool finite_inputs(const emulator::VehicleInputs& in) {
  bool finite = std::isfinite(in.steering_wheel_angle) && std::isfinite(in.driver_steering_torque) &&
                std::isfinite(in.accelerator_pedal) && std::isfinite(in.master_cylinder_pressure) &&
                std::isfinite(in.eps.assist_torque) && std::isfinite(in.road.grade) && std::isfinite(in.road.bank);
  for (std::size_t i = 0; i < emulator::wheel::count; ++i) {
    finite = finite && std::isfinite(in.esc.brake_pressure[i]) && std::isfinite(in.road.friction_coefficient[i]);
  }
  return finite;
}

// A directory of this process for the files (the reader takes a path: it reads the file twice).
const std::filesystem::path& scratch() {
  static const std::filesystem::path directory = [] {
    const auto path =
        std::filesystem::temp_directory_path() / ("hilemu-input-csv-fuzzer-" + std::to_string(::getpid()));
    std::filesystem::create_directories(path);
    return path;
  }();
  return directory;
}

const emulator::VehicleParameters& vehicle_parameters() {
  static const emulator::VehicleParameters parameters = emulator::load_preset("bicycle_carsim");
  return parameters;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = scratch() / "drive.csv";
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  emulator::manoeuvres::InputSeries series;
  try {
    hil::InputCsvSource source{file, emulator::VehicleInputs{}};
    check(source.samples() >= 1);
    double time = 0.0;
    emulator::VehicleInputs inputs;
    while (source.next(time, inputs)) {
      check(time >= 0.0 && time <= hil::default_max_input_seconds);
      check(series.time.empty() || time > series.time.back());
      check(finite_inputs(inputs));
      series.time.push_back(time);
      series.inputs.push_back(inputs);
    }
    check(series.time.size() == source.samples());
    check(series.time.back() == source.end_time());
    series.end_time = source.end_time();
  } catch (const hil::InputCsvError&) {
    return 0;
  }
  // Written back and read again, the same samples: the second writing gives the same bytes (17
  // significant digits name each double exactly).
  const std::filesystem::path written = scratch() / "written.csv";
  const std::filesystem::path rewritten = scratch() / "rewritten.csv";
  hil::write_input_csv(written, series);
  hil::write_input_csv(rewritten, hil::read_input_csv(written, emulator::VehicleInputs{}));
  const auto bytes = [](const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  check(bytes(written) == bytes(rewritten));
  // The first second of the drive (bounded work per input, whatever its span).
  emulator::Vehicle vehicle{vehicle_parameters()};
  vehicle.reset(10.0);
  emulator::manoeuvres::SeriesInputSource source{series};
  emulator::manoeuvres::InputCursor cursor{source};
  for (int step = 0; step < 1000; ++step) {
    vehicle.step(cursor.at(step * vehicle.step_size()));
    check(std::isfinite(vehicle.outputs().vehicle_speed));
  }
  return 0;
}
