# The emulator layer: vehicle models, tires, powertrain, presets. Knows nothing of CAN or wall-clock
# time; depends on Eigen, toml++ (preset files), the common helpers (hilemu::common) and the standard
# library only.
add_library(hilemu_emulator
  vehicle.cpp
  vehicle_input_sanitizer.cpp
  vehicle_outputs.cpp
  data_file_lookup.cpp
  parameter_loader.cpp
  road.cpp
  road_loader.cpp
  two_track_model.cpp
  bicycle_model.cpp
  brake_system.cpp
  powertrain.cpp
  steering_system.cpp
  linearization.cpp
  differential.cpp
  tires/tire_model.cpp
  tires/tire_registry.cpp
  tires/tir_file.cpp
  tires/magic_formula_6_tire.cpp)
add_library(hilemu::emulator ALIAS hilemu_emulator)
target_link_libraries(hilemu_emulator
  PUBLIC hilemu::compile_options hilemu::common Eigen3::Eigen
  PRIVATE tomlplusplus::tomlplusplus)
# Eigen's SIMD paths may reorder reductions differently on other CPUs; the model is scalar code with
# fixed-size vectors, so vectorisation buys little (measured in docs/model.md) and is switched off for
# bit-identical results everywhere.
target_compile_definitions(hilemu_emulator PUBLIC EIGEN_DONT_VECTORIZE
  PRIVATE HILEMU_SOURCE_PRESETS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/presets"
          HILEMU_SOURCE_ROADS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/roads"
          HILEMU_SOURCE_TIRES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tires/data")
