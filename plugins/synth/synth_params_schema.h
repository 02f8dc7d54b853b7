// The synthetic scene's parameters as a dirtflow parameter table, shared by
// the `synthetic_scene` source and the `dirtflow synth` command: one table binds
// each SynthParams field to its name, unit and description.
#pragma once

#include <dirtflow/param_table.h>
#include <dirtflow/plugin.h>

#include "synth/synth_params.h"

namespace dirtflow::plugins {

/// Every SynthParams field, bound to its parameter.
const ParamTable<stages::SynthParams>& synth_param_table();
/// Every SynthParams field, defaults from SynthParams{}.
ParamSchema synth_param_schema();
/// SynthParams from validated parameters; throws std::invalid_argument naming
/// the field when SynthParams::validate() refuses the combination.
stages::SynthParams synth_params_from(const Params& params);
/// Adds the `dirtflow synth` command.
void register_synth_command(Registry& registry);

}  // namespace dirtflow::plugins
