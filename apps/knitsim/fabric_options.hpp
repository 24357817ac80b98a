#pragma once
// The options every subcommand shares: the loop parameters, the fabric size, the origin, yarn
// colours and diameters, and --spec FILE. Values on the command line override the spec file.

#include <CLI/CLI.hpp>
#include <iosfwd>
#include <map>
#include <string>

#include "knitsim/fabric.hpp"

namespace knitsim::cli {

class FabricOptions {
 public:
  //! Adds the shared options to a subcommand.
  void addTo(CLI::App& command);
  //! Defaults, then the spec file, then the command line; validated. Throws InvalidInputError.
  //! A valid but implausible fabric (tightness factor outside the knittable range) gets a
  //! "knitsim: warning: ..." line on the warning stream.
  [[nodiscard]] FabricSpec resolve() const;
  //! The fabric of resolve(), with its warnings (floats longer than --max-float) on stderr and,
  //! while it relaxes, the relaxation's progress (a line on a terminal; each round with -v).
  [[nodiscard]] Fabric build() const;
  //! The same for a spec already resolved (and perhaps changed) by the caller.
  [[nodiscard]] Fabric build(FabricSpec resolved) const;
  //! -v, --verbose: the relaxation's energy on stderr (render adds the GL driver and timings).
  [[nodiscard]] bool verbose() const { return verbose_; }
  //! Where warnings go (std::cerr by default); nullptr drops them.
  void setWarningStream(std::ostream* stream) {
    warnings_ = stream;
    warningsSet_ = true;
  }

 private:
  std::map<std::string, std::string> values_;  // spec key -> text as given
  std::map<std::string, CLI::Option*> options_;
  std::string specPath_;
  std::ostream* warnings_ = nullptr;
  bool warningsSet_ = false;
  bool verbose_ = false;
};

}  // namespace knitsim::cli
