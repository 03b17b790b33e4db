// The commands of the ingest libraries, for the lfedit program's table (render/app/), and the
// pieces the render commands build on (`info` of a light field, `bench pack`).
#pragma once

#include <string>
#include <vector>

#include "args.hpp"

namespace lf {

// ingest, pack.
std::vector<Command> ingest_commands();

// lfedit info NAME.lf: the manifest and texture of a light field (render's `info` adds --gpu).
int run_info_lightfield(const std::vector<std::string>& args);

// lfedit bench pack [...]: the arguments after "pack"; `lfedit bench` dispatches to it.
int run_bench_pack(const std::vector<std::string>& args);

}  // namespace lf
