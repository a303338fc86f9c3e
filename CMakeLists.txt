cmake_minimum_required(VERSION 3.22)
project(quadtune VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(QUADTUNE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(QUADTUNE_BUILD_BENCH "Build the Google Benchmark programs" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt CONFIG REQUIRED)
find_package(TBB REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# MPI (docs/distributed.md): `tune --mpi` and `validate --mpi` spread a batch over the ranks of
# an MPI job. QUADTUNE_MPI = AUTO (the default) builds it when an MPI C library is found, and
# looks again at every configure (so a build folder made before Open MPI was installed picks
# it up); ON requires it; OFF builds without it (then --mpi says so and exits 2). Only the C
# API is used, and the MPI sources (tuner/evaluation/mpi_*.cpp, app/mpi_session.cpp) are compiled only
# with it.
set(QUADTUNE_MPI AUTO CACHE STRING "Build the MPI back-end (tune/validate --mpi): AUTO, ON or OFF")
set_property(CACHE QUADTUNE_MPI PROPERTY STRINGS AUTO ON OFF)
set(QUADTUNE_WITH_MPI OFF)
if(NOT QUADTUNE_MPI STREQUAL "OFF")
  enable_language(C)  # FindMPI's C component checks with the C compiler
  find_package(MPI COMPONENTS C QUIET)
  if(MPI_C_FOUND)
    set(QUADTUNE_WITH_MPI ON)
  elseif(QUADTUNE_MPI STREQUAL "ON")
    message(FATAL_ERROR "QUADTUNE_MPI=ON, but no MPI C library was found: install Open MPI "
                        "(libopenmpi-dev, openmpi-bin; scripts/setup does) or pass -DQUADTUNE_MPI=OFF")
  endif()
endif()
message(STATUS "quadtune: MPI back-end ${QUADTUNE_WITH_MPI} (QUADTUNE_MPI=${QUADTUNE_MPI})")

if(TARGET NLopt::nlopt_cxx)
  set(QUADTUNE_NLOPT NLopt::nlopt_cxx)
else()
  set(QUADTUNE_NLOPT NLopt::nlopt)
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
# Results must not depend on the instruction set (docs/model.md#simulations-in-lanes): no
# multiply-add is ever fused (the lane path is compiled for targets that have FMA), and sqrt
# is the plain instruction (errno is never read).
add_compile_options(-ffp-contract=off -fno-math-errno)
# Eigen aligns its fixed-size types to the widest vector the compiler may use, so a file built
# for AVX would lay out a struct holding a Vector4d differently from one built for SSE2: the
# lane kernels (compiled per instruction set) share such structs with the rest. One alignment
# for every file keeps one layout.
add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MAX_STATIC_ALIGN_BYTES=16)
# GCC 12 reports false -Wrestrict positives inside std::string assignment at -O2/-O3
# (GCC bug 105329, fixed in GCC 13); they point into libstdc++, not at this code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()

# The optimisation level per layer (bench/results/build.md): the simulation (core/, trajgen/,
# the lane kernels) is the hot path and keeps the build type's -O3; the layers above it spend
# their time in the simulation they call, not in their own code, and build at -O2 (tuner/: the
# optimizers' own arithmetic) or -O1 (report/, study/, service/, app/: parsing, files, text),
# which takes a third off their compile time and nothing off a job's speed. Results do not
# change: the arithmetic is IEEE at every level (-ffp-contract=off, no -ffast-math).
# QUADTUNE_UPPER_LAYERS_O3=ON builds every layer at the build type's level.
option(QUADTUNE_UPPER_LAYERS_O3 "Build the layers above the simulation at the build type's -O level too" OFF)
function(quadtune_optimize target level)
  if(NOT QUADTUNE_UPPER_LAYERS_O3)
    target_compile_options(${target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo,MinSizeRel>:-O${level}>)
  endif()
endfunction()

# A unity build (CMake's UNITY_BUILD: batches of a library's files compiled as one) parses the
# headers every file of a layer shares (Eigen, JSON, TOML, spdlog) once per batch instead of
# once per file; bench/results/build.md measures it. Off for a development folder whose one
# edited file would otherwise recompile its whole batch.
option(QUADTUNE_UNITY_BUILD "Compile the layers above the simulation in unity batches (faster first build)" ON)
function(quadtune_unity target)
  if(QUADTUNE_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
endfunction()

# Each library takes every source of its folder, so adding a concept is adding a file.
file(GLOB QUADTUNE_TRAJGEN_SOURCES CONFIGURE_DEPENDS trajgen/*.cpp)
add_library(quadtune_trajgen STATIC ${QUADTUNE_TRAJGEN_SOURCES})
target_include_directories(quadtune_trajgen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(quadtune_trajgen PUBLIC Eigen3::Eigen)

# core/ holds the vehicle, the controllers and the closed-loop simulation; the simulation
# reads its references from trajgen.
file(GLOB_RECURSE QUADTUNE_CORE_SOURCES CONFIGURE_DEPENDS core/*.cpp)
# The lane kernels per instruction set (docs/model.md#simulations-in-lanes): one object per
# target, each compiled with that target's flags; Highway tells at run time which the machine
# can run. Only the baseline kernel exists off x86-64.
find_package(hwy CONFIG REQUIRED)
# QUADTUNE_LANE_KERNELS = all (the default: a portable executable, every kernel that Highway may
# pick at run time) or native (the baseline kernel and the configure host's best one only: two
# fewer translation units for a quick local build, the same results; like Ceres'
# SCHUR_SPECIALIZATIONS). An executable built `native` still runs anywhere: on a machine
# without that instruction set it runs the baseline kernel.
set(QUADTUNE_LANE_KERNELS all CACHE STRING "Lane kernels to build: all (portable) or native (this host's best and the baseline)")
set_property(CACHE QUADTUNE_LANE_KERNELS PROPERTY STRINGS all native)
set(QUADTUNE_LANE_KERNELS_X86 sse4 avx2 avx512)
foreach(isa ${QUADTUNE_LANE_KERNELS_X86})
  list(REMOVE_ITEM QUADTUNE_CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/core/simd/lane_kernel_${isa}.cpp)
endforeach()
set(QUADTUNE_LANE_KERNELS_BUILT "")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  if(QUADTUNE_LANE_KERNELS STREQUAL "all")
    set(QUADTUNE_LANE_KERNELS_BUILT ${QUADTUNE_LANE_KERNELS_X86})
  elseif(QUADTUNE_LANE_KERNELS STREQUAL "native")
    # The host's flags as the kernel reports them; Highway still checks the operating
    # system's support at run time before it picks the kernel.
    set(cpu_flags "")
    if(EXISTS /proc/cpuinfo)
      file(STRINGS /proc/cpuinfo cpu_flags REGEX "^flags" LIMIT_COUNT 1)
    endif()
    if(cpu_flags MATCHES " avx512f" AND cpu_flags MATCHES " avx512vl" AND cpu_flags MATCHES " avx512dq"
       AND cpu_flags MATCHES " avx512bw" AND cpu_flags MATCHES " fma")
      set(QUADTUNE_LANE_KERNELS_BUILT avx512)
    elseif(cpu_flags MATCHES " avx2")
      set(QUADTUNE_LANE_KERNELS_BUILT avx2)
    elseif(cpu_flags MATCHES " sse4_2")
      set(QUADTUNE_LANE_KERNELS_BUILT sse4)
    endif()
  else()
    message(FATAL_ERROR "QUADTUNE_LANE_KERNELS=${QUADTUNE_LANE_KERNELS}: expected all or native")
  endif()
endif()
message(STATUS "quadtune: lane kernels baseline ${QUADTUNE_LANE_KERNELS_BUILT} (QUADTUNE_LANE_KERNELS=${QUADTUNE_LANE_KERNELS})")
# The lane kernels per instruction set (docs/model.md#simulations-in-lanes): one object per
# target, each compiled with that target's flags; Highway tells at run time which the machine
# can run. Only the baseline kernel exists off x86-64.
set(QUADTUNE_LANE_KERNEL_DEFS "")
foreach(isa ${QUADTUNE_LANE_KERNELS_X86})
  string(TOUPPER ${isa} ISA)
  if(isa IN_LIST QUADTUNE_LANE_KERNELS_BUILT)
    list(APPEND QUADTUNE_LANE_KERNEL_DEFS QUADTUNE_LANE_KERNEL_${ISA}=1)
  else()
    list(APPEND QUADTUNE_LANE_KERNEL_DEFS QUADTUNE_LANE_KERNEL_${ISA}=0)
  endif()
endforeach()
if(QUADTUNE_LANE_KERNELS_BUILT)
  set(lane_kernel_sources "")
  foreach(isa ${QUADTUNE_LANE_KERNELS_BUILT})
    list(APPEND lane_kernel_sources core/simd/lane_kernel_${isa}.cpp)
  endforeach()
  add_library(quadtune_lane_kernels OBJECT ${lane_kernel_sources})
  target_include_directories(quadtune_lane_kernels PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(quadtune_lane_kernels PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
  target_compile_definitions(quadtune_lane_kernels PRIVATE ${QUADTUNE_LANE_KERNEL_DEFS})
  # Each a subset of what Highway requires of its target of the same name, so a kernel runs
  # wherever Highway reports its target. Eigen insists on FMA beside AVX-512; nothing is fused
  # all the same (-ffp-contract=off above).
  set_source_files_properties(core/simd/lane_kernel_sse4.cpp PROPERTIES COMPILE_OPTIONS "-msse4.2")
  set_source_files_properties(core/simd/lane_kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
  set_source_files_properties(core/simd/lane_kernel_avx512.cpp PROPERTIES COMPILE_OPTIONS
    "-mavx512f;-mavx512vl;-mavx512dq;-mavx512bw;-mfma")
  list(APPEND QUADTUNE_CORE_SOURCES $<TARGET_OBJECTS:quadtune_lane_kernels>)
endif()
# The version lives in one generated file (core/version.hpp): a bump recompiles that file only.
configure_file(cmake/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp @ONLY)
list(APPEND QUADTUNE_CORE_SOURCES ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
add_library(quadtune_core STATIC ${QUADTUNE_CORE_SOURCES})
target_include_directories(quadtune_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(quadtune_core PUBLIC quadtune_trajgen Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE hwy::hwy)
# Only the dispatcher needs to know which kernels exist.
set_source_files_properties(core/simd/lane_dispatch.cpp PROPERTIES COMPILE_DEFINITIONS "${QUADTUNE_LANE_KERNEL_DEFS}")

file(GLOB_RECURSE QUADTUNE_TUNER_SOURCES CONFIGURE_DEPENDS tuner/*.cpp)
file(GLOB QUADTUNE_TUNER_MPI_SOURCES CONFIGURE_DEPENDS tuner/evaluation/mpi_*.cpp)
list(REMOVE_ITEM QUADTUNE_TUNER_SOURCES ${QUADTUNE_TUNER_MPI_SOURCES})
add_library(quadtune_tuner STATIC ${QUADTUNE_TUNER_SOURCES})
quadtune_optimize(quadtune_tuner 2)
quadtune_unity(quadtune_tuner)
target_include_directories(quadtune_tuner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(quadtune_tuner PUBLIC quadtune_core ${QUADTUNE_NLOPT} TBB::tbb
  spdlog::spdlog tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json Threads::Threads)
# The MPI back-end is a library of its own, so that finding Open MPI (as the test command's
# setup installs it) changes the command line of the MPI files and of the executable's few
# files that test QUADTUNE_MPI, and of nothing in core/, tuner/, service/, study/ or report/:
# the test command builds on the first build's objects (scripts/check-incremental-build).
if(QUADTUNE_WITH_MPI)
  add_library(quadtune_tuner_mpi STATIC ${QUADTUNE_TUNER_MPI_SOURCES})
  # PRIVATE: what links it gets Open MPI's libraries, not its include directories (which would
  # change the command line of every file of the executable).
  target_link_libraries(quadtune_tuner_mpi PUBLIC quadtune_tuner PRIVATE MPI::MPI_C)
  quadtune_optimize(quadtune_tuner_mpi 2)
endif()

# report/: SVG plots and the HTML report; no dependency on the simulation.
file(GLOB QUADTUNE_REPORT_SOURCES CONFIGURE_DEPENDS report/*.cpp)
add_library(quadtune_report STATIC ${QUADTUNE_REPORT_SOURCES})
quadtune_optimize(quadtune_report 1)
quadtune_unity(quadtune_report)
target_include_directories(quadtune_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(quadtune_report PUBLIC nlohmann_json::nlohmann_json)
# report/ depends on nothing of ours, so any layer may render with it: the tuner writes the
# validation report of every tuning run (tuner/robust/validation.hpp).
target_link_libraries(quadtune_tuner PUBLIC quadtune_report)

# service/: the durable job store (SQLite) and the workers that drain it.
find_package(SQLite3 REQUIRED)
file(GLOB QUADTUNE_SERVICE_SOURCES CONFIGURE_DEPENDS service/*.cpp)
add_library(quadtune_service STATIC ${QUADTUNE_SERVICE_SOURCES})
quadtune_optimize(quadtune_service 1)
quadtune_unity(quadtune_service)
target_include_directories(quadtune_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(quadtune_service PUBLIC quadtune_tuner SQLite::SQLite3)

# study/: the paper's study reproduced (quadtune reproduce): tuning runs, cases, report.
file(GLOB QUADTUNE_STUDY_SOURCES CONFIGURE_DEPENDS study/*.cpp)
add_library(quadtune_study STATIC ${QUADTUNE_STUDY_SOURCES})
quadtune_optimize(quadtune_study 1)
quadtune_unity(quadtune_study)
target_include_directories(quadtune_study PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(quadtune_study PUBLIC quadtune_tuner quadtune_report)

file(GLOB QUADTUNE_APP_SOURCES CONFIGURE_DEPENDS app/*.cpp)
if(NOT QUADTUNE_WITH_MPI)
  list(FILTER QUADTUNE_APP_SOURCES EXCLUDE REGEX "/app/mpi_session\\.cpp$")
endif()
add_executable(quadtune ${QUADTUNE_APP_SOURCES})
quadtune_optimize(quadtune 1)
# The files that read the MPI switch (below) have source properties, so CMake compiles them
# alone, outside the batches; a change to the switch recompiles them only.
quadtune_unity(quadtune)
# cpp-httplib pulls in <resolv.h>, whose `_res` macro breaks Eigen's product kernels in any
# file of the same batch that follows: the two files that include it compile alone.
set_source_files_properties(app/cmd_serve.cpp app/http_server.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(quadtune PRIVATE quadtune_service quadtune_study quadtune_report quadtune_tuner CLI11::CLI11)
# The MPI switch reaches only the app files that read it (QUADTUNE_MPI) and Open MPI's headers
# only those that include them, found here by their text, so that installing Open MPI
# recompiles those few files and no other (scripts/check-incremental-build). -Werror=undef
# turns a file that reads the switch without being listed here into a compile error (re-run
# cmake after adding the switch to a file).
target_compile_options(quadtune PRIVATE -Werror=undef)
foreach(src ${QUADTUNE_APP_SOURCES})
  file(STRINGS ${src} reads_switch REGEX "QUADTUNE_MPI")
  if(reads_switch)
    set_property(SOURCE ${src} APPEND PROPERTY COMPILE_DEFINITIONS QUADTUNE_MPI=$<BOOL:${QUADTUNE_WITH_MPI}>)
  endif()
  file(STRINGS ${src} includes_mpi REGEX "#include \"(app/mpi_session|tuner/evaluation/mpi_backend|tuner/evaluation/mpi_c)\\.hpp\"")
  if(includes_mpi AND QUADTUNE_WITH_MPI)
    set_property(SOURCE ${src} APPEND PROPERTY INCLUDE_DIRECTORIES
      $<TARGET_PROPERTY:MPI::MPI_C,INTERFACE_INCLUDE_DIRECTORIES>)
  endif()
endforeach()
if(QUADTUNE_WITH_MPI)
  target_link_libraries(quadtune PRIVATE quadtune_tuner_mpi)
endif()
# `quadtune serve` (app/cmd_serve.cpp, app/http_server.*) is the only user of cpp-httplib: the dashboard's routes
# (service/dashboard_routes.hpp) know nothing of it. Debian's libcpp-httplib-dev ships it as a
# compiled library with a pkg-config file whose flags (OpenSSL, zlib, Brotli support) must match
# the library's build.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPHTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(quadtune PRIVATE PkgConfig::CPPHTTPLIB)
# Where `reproduce` finds the shipped gain sets by default (--data overrides).
target_compile_definitions(quadtune PRIVATE QUADTUNE_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

if(QUADTUNE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(QUADTUNE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB QUADTUNE_BENCHES CONFIGURE_DEPENDS bench/*.cpp)
  foreach(bench_src ${QUADTUNE_BENCHES})
    get_filename_component(bench_name ${bench_src} NAME_WE)
    add_executable(${bench_name} ${bench_src})
    # quadtune_service builds on the tuner: the dashboard's benchmark reads a job store.
    target_link_libraries(${bench_name} PRIVATE quadtune_service benchmark::benchmark hwy::hwy)
  endforeach()
  # The MPI overhead driver runs under mpirun with its own main (bench/results/mpi.md).
  if(QUADTUNE_WITH_MPI)
    add_executable(bench_mpi_batch bench/mpi/bench_mpi_batch.cpp)
    target_link_libraries(bench_mpi_batch PRIVATE quadtune_tuner_mpi MPI::MPI_C)
  endif()
endif()

# The Pareto benchmark's pagmo reference (bench/pareto/pagmo_reference.cpp,
# bench/results/pareto/pareto.md): built only where pagmo is installed (scripts/setup --bench);
# it links pagmo and nlohmann_json, nothing of quadtune, so the normal build never needs pagmo.
find_package(Pagmo CONFIG QUIET)
if(Pagmo_FOUND)
  add_executable(pagmo_reference bench/pareto/pagmo_reference.cpp)
  target_link_libraries(pagmo_reference PRIVATE Pagmo::pagmo nlohmann_json::nlohmann_json)
endif()
