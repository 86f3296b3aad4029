#pragma once
// `hilemu sweep slurm`, a subcommand of `hilemu sweep` (sweep_command.cpp adds it), in a file of its
// own: the Slurm job array of a sweep (docs/sweeps.md, "Slurm").

#include <CLI/CLI.hpp>

namespace hilemu::hil {

void add_sweep_slurm_command(CLI::App& sweep_command);

}  // namespace hilemu::hil
