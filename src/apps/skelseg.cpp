// skelseg: the command-line entry point. Argument parsing and wiring only.
#include <CLI/CLI.hpp>
#include <iostream>

#include "skelseg/core/error.h"

int main(int argc, char** argv) {
  CLI::App app{"skelseg: RGB-D scans of plush toys to rigged, skinned meshes"};
  app.set_version_flag("--version", std::string("skelseg ") + SKELSEG_VERSION);
  app.require_subcommand(1);
  CLI11_PARSE(app, argc, argv);
  return skelseg::kExitOk;
}
