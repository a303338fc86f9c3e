#pragma once
// The version quadtune reports (--version, every summary's "software" field). It is defined in
// one generated file (build/generated/version.cpp, from cmake/version.cpp.in) so that a version
// bump recompiles that file alone, not every file that could have read a macro.
namespace quadtune {

/// "0.1.0": the project's version from CMakeLists.txt.
const char* version();

}  // namespace quadtune
