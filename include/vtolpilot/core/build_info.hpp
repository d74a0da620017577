#pragma once

namespace vtol {

struct BuildInfo {
  const char* version;
  const char* git_revision;
  const char* build_type;
  const char* target_arch;
  const char* compiler;
};

const BuildInfo& build_info();

}  // namespace vtol
