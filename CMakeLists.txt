cmake_minimum_required(VERSION 3.20)
project(slitmap VERSION 0.1.0 LANGUAGES CXX)

# Build conventions: C++17, Release unless asked otherwise, warnings on and clean.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SLITMAP_USE_CHOLMOD "Use SuiteSparse CHOLMOD for the sparse solves" ON)
option(SLITMAP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SLITMAP_SANITIZE "Instrument everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SLITMAP_FUZZ "Build the libFuzzer targets (clang; implies SLITMAP_SANITIZE)" OFF)

# Sanitizer and fuzzing builds (tools/sanitize.sh, tools/fuzz.sh): one build directory holds
# both, every target instrumented, any UB report fatal.
if(SLITMAP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SLITMAP_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  set(SLITMAP_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(SLITMAP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- Dependencies (Debian packages; see tools/setup.sh and ../shared/DEPS.md) ----
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED CONFIG)            # no version file: never ask for one
find_package(TinyGLTF REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(OpenImageIO 2.4 REQUIRED CONFIG)
# OpenImageIO's imported target lists /usr/include/opencv4 even when OpenCV is absent.
foreach(_t OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  get_target_property(_inc ${_t} INTERFACE_INCLUDE_DIRECTORIES)
  if(_inc)
    list(FILTER _inc EXCLUDE REGEX "opencv4")
    set_target_properties(${_t} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_inc}")
  endif()
endforeach()
# OpenSubdiv's own CMake config references a static library Debian does not ship.
find_path(OPENSUBDIV_INCLUDE_DIR opensubdiv/far/topologyRefiner.h REQUIRED)
find_library(OPENSUBDIV_CPU_LIBRARY osdCPU REQUIRED)
add_library(slitmap_opensubdiv INTERFACE)
target_include_directories(slitmap_opensubdiv INTERFACE ${OPENSUBDIV_INCLUDE_DIR})
target_link_libraries(slitmap_opensubdiv INTERFACE ${OPENSUBDIV_CPU_LIBRARY})

set(SLITMAP_HAVE_CHOLMOD OFF)
if(SLITMAP_USE_CHOLMOD)
  find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
  find_library(CHOLMOD_LIBRARY cholmod)
  if(CHOLMOD_INCLUDE_DIR AND CHOLMOD_LIBRARY)
    set(SLITMAP_HAVE_CHOLMOD ON)
    message(STATUS "slitmap: CHOLMOD found (${CHOLMOD_LIBRARY})")
  else()
    message(WARNING "slitmap: CHOLMOD not found; falling back to Eigen SimplicialLDLT")
  endif()
endif()

# Third-party headers are system headers: their own warnings are not ours.
foreach(_t OpenMeshCore Eigen3::Eigen TinyGLTF::TinyGLTF)
  get_target_property(_inc ${_t} INTERFACE_INCLUDE_DIRECTORIES)
  if(_inc)
    set_target_properties(${_t} PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${_inc}")
  endif()
endforeach()

# -Wno-maybe-uninitialized: GCC 12 false positive on OpenMesh::VectorT, whose default
# constructor leaves components uninitialized by design (reported inside libstdc++).
set(SLITMAP_WARNINGS -Wall -Wextra -Wpedantic)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND SLITMAP_WARNINGS -Wno-maybe-uninitialized)
endif()

# ---- Core library: mesh -> topology -> slit map (no OpenImageIO here: it costs 0.36 s/start) ----
add_library(slitmap_core
  src/error.cpp
  src/atomic_file.cpp
  src/progress.cpp
  src/mesh.cpp
  src/mesh_io.cpp
  src/mesh_clean.cpp
  src/topology.cpp
  src/sparse_solver.cpp
  src/cotan_laplacian.cpp
  src/slit_map.cpp
  src/map_quality.cpp
  src/mapped_mesh_io.cpp
  src/pipeline.cpp
  src/report.cpp
  src/generate.cpp
  src/image.cpp
  src/uv_stretch.cpp
  src/even_layout.cpp
  src/fold_untangle.cpp
  src/file_refs.cpp
  src/memory_budget.cpp
  src/atlas_layout.cpp
  src/bake.cpp
  src/domain_locator.cpp
  src/grid_spacing.cpp
  src/pole_cap.cpp
  src/quad_mesh.cpp
  src/quad_remesh.cpp
  src/quad_quality.cpp
  src/quad_io.cpp
  src/cage.cpp
)
set_target_properties(slitmap_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(slitmap_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(slitmap_core PUBLIC Eigen3::Eigen OpenMeshCore nlohmann_json::nlohmann_json slitmap_opensubdiv ${CMAKE_DL_LIBS}
                                   PRIVATE TinyGLTF::TinyGLTF)
target_compile_options(slitmap_core PRIVATE ${SLITMAP_WARNINGS})
target_compile_definitions(slitmap_core PUBLIC _USE_MATH_DEFINES
  SLITMAP_VERSION="${PROJECT_VERSION}")
if(SLITMAP_HAVE_CHOLMOD)
  target_include_directories(slitmap_core PRIVATE ${CHOLMOD_INCLUDE_DIR})
  target_link_libraries(slitmap_core PRIVATE ${CHOLMOD_LIBRARY})
  target_compile_definitions(slitmap_core PRIVATE SLITMAP_HAVE_CHOLMOD=1)
endif()

# ---- Image module (OpenImageIO): loaded by the CLI only for atlas/diff ----
add_library(slitmap_image SHARED src/image/image_io.cpp src/image/atlas_job.cpp src/image/gltf_export.cpp
  src/image/export_job.cpp src/image/image_commands.cpp src/cli/args.cpp)
target_link_libraries(slitmap_image PUBLIC slitmap_core OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util
                                    PRIVATE TinyGLTF::TinyGLTF)
target_compile_options(slitmap_image PRIVATE ${SLITMAP_WARNINGS})
set_target_properties(slitmap_image PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# ---- Command-line tool (thin over the library) ----
add_executable(slitmap src/cli/main.cpp src/cli/args.cpp src/cli/commands.cpp src/cli/single_thread_env.cpp)
target_link_libraries(slitmap PRIVATE slitmap_core ${CMAKE_DL_LIBS})
add_dependencies(slitmap slitmap_image)
target_compile_options(slitmap PRIVATE ${SLITMAP_WARNINGS})

# ---- Benchmark and sample generator ----
add_executable(slitmap_bench tools/bench_map.cpp src/cli/single_thread_env.cpp)
target_link_libraries(slitmap_bench PRIVATE slitmap_core)
target_compile_options(slitmap_bench PRIVATE ${SLITMAP_WARNINGS})
if(SLITMAP_HAVE_CHOLMOD)
  target_include_directories(slitmap_bench PRIVATE ${CHOLMOD_INCLUDE_DIR})
  target_link_libraries(slitmap_bench PRIVATE ${CHOLMOD_LIBRARY})
  target_compile_definitions(slitmap_bench PRIVATE SLITMAP_HAVE_CHOLMOD=1)
endif()

add_executable(slitmap_bench_atlas tools/bench_atlas.cpp src/cli/single_thread_env.cpp)
target_link_libraries(slitmap_bench_atlas PRIVATE slitmap_image)
target_compile_options(slitmap_bench_atlas PRIVATE ${SLITMAP_WARNINGS})

add_executable(slitmap_samples tools/make_samples.cpp)
target_link_libraries(slitmap_samples PRIVATE slitmap_core OpenImageIO::OpenImageIO)
target_compile_options(slitmap_samples PRIVATE ${SLITMAP_WARNINGS})

if(SLITMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SLITMAP_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
