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
option(SLITMAP_USE_HYPRE "Build the AMG-PCG solver path (hypre BoomerAMG, --solver amg)" ON)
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

# ---- Libraries, one per stage (docs/architecture.md) ----
# Each stage links only the stages below it, so a call that runs upward does not link;
# tools/check_layers.py (a test) also refuses an upward #include.
#   util < io < repair < map < atlas, quad < cage < displace < jobs (core) ; image, gltf, jobs (image module)
function(slitmap_stage name)
  add_library(slitmap_${name} STATIC ${ARGN})
  set_target_properties(slitmap_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(slitmap_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_options(slitmap_${name} PRIVATE ${SLITMAP_WARNINGS})
  target_compile_definitions(slitmap_${name} PUBLIC _USE_MATH_DEFINES SLITMAP_VERSION="${PROJECT_VERSION}")
endfunction()

slitmap_stage(util src/util/error.cpp src/util/atomic_file.cpp src/util/progress.cpp src/util/memory_budget.cpp
  src/util/mesh.cpp src/util/image.cpp)
target_link_libraries(slitmap_util PUBLIC Eigen3::Eigen OpenMeshCore)

slitmap_stage(io src/io/mesh_io.cpp src/io/reader_common.cpp src/io/read_obj.cpp src/io/read_ply.cpp src/io/read_off.cpp
  src/io/read_stl.cpp src/io/read_gltf.cpp src/io/file_refs.cpp src/io/generate.cpp)
target_link_libraries(slitmap_io PUBLIC slitmap_util PRIVATE TinyGLTF::TinyGLTF)

slitmap_stage(repair src/repair/mesh_clean.cpp src/repair/topology.cpp)
target_link_libraries(slitmap_repair PUBLIC slitmap_io)

slitmap_stage(map src/map/cotan_laplacian.cpp src/map/sparse_solver.cpp src/map/amg_pcg.cpp src/map/slit_map.cpp
  src/map/map_quality.cpp src/map/domain_locator.cpp src/map/mapped_mesh_io.cpp)
target_link_libraries(slitmap_map PUBLIC slitmap_repair ${CMAKE_DL_LIBS})
# hypre (Debian libhypre-dev 2.26) is an MPI build: no CMake config of its own; it needs
# MPI's C headers and library (Open MPI from mpi-default-dev), found with FindMPI.
if(SLITMAP_USE_HYPRE)
  find_path(HYPRE_INCLUDE_DIR HYPRE_parcsr_ls.h PATH_SUFFIXES hypre)
  find_library(HYPRE_LIBRARY HYPRE)
  set(MPI_CXX_SKIP_MPICXX TRUE)  # the C API only, called from C++
  find_package(MPI COMPONENTS CXX)
  if(HYPRE_INCLUDE_DIR AND HYPRE_LIBRARY AND MPI_CXX_FOUND)
    message(STATUS "slitmap: hypre found (${HYPRE_LIBRARY}); --solver amg available")
    target_include_directories(slitmap_map SYSTEM PRIVATE ${HYPRE_INCLUDE_DIR})
    target_link_libraries(slitmap_map PRIVATE ${HYPRE_LIBRARY} MPI::MPI_CXX)
    target_compile_definitions(slitmap_map PRIVATE SLITMAP_HAVE_HYPRE=1)
  else()
    message(WARNING "slitmap: hypre or MPI not found; only the CHOLMOD solver is built (--solver amg unavailable)")
  endif()
endif()
if(SLITMAP_HAVE_CHOLMOD)
  target_include_directories(slitmap_map PRIVATE ${CHOLMOD_INCLUDE_DIR})
  target_link_libraries(slitmap_map PUBLIC ${CHOLMOD_LIBRARY})
  target_compile_definitions(slitmap_map PRIVATE SLITMAP_HAVE_CHOLMOD=1)
endif()

slitmap_stage(atlas src/atlas/uv_stretch.cpp src/atlas/even_layout.cpp src/atlas/layout_coarsen.cpp src/atlas/loop_choice.cpp src/atlas/fold_untangle.cpp
  src/atlas/atlas_layout.cpp src/atlas/input_faces.cpp src/atlas/asset_mesh.cpp src/atlas/texture_set.cpp src/atlas/part_packing.cpp
  src/atlas/bake.cpp)
target_link_libraries(slitmap_atlas PUBLIC slitmap_map)

slitmap_stage(quad src/quad/adaptive_grid.cpp src/quad/lattice_surface.cpp src/quad/grid_spacing.cpp src/quad/quad_mesh.cpp src/quad/quad_remesh.cpp src/quad/pole_cap.cpp
  src/quad/quad_quality.cpp src/quad/quad_io.cpp)
target_link_libraries(slitmap_quad PUBLIC slitmap_map)

slitmap_stage(cage src/cage/cage.cpp)
target_link_libraries(slitmap_cage PUBLIC slitmap_quad slitmap_opensubdiv)

# Displacement maps on the cage's limit surface, baked in the scan's atlas.
slitmap_stage(displace src/displace/surface_distance.cpp src/displace/displacement_map.cpp)
target_link_libraries(slitmap_displace PUBLIC slitmap_cage slitmap_atlas)

# The jobs of the core: `map` as one call, the JSON reports.
slitmap_stage(jobs src/jobs/pipeline.cpp src/jobs/report.cpp src/jobs/cage_job.cpp src/jobs/quad_job.cpp)
target_link_libraries(slitmap_jobs PUBLIC slitmap_displace slitmap_cage slitmap_atlas nlohmann_json::nlohmann_json)

# Everything up to the bakes, without OpenImageIO (its libraries cost 0.36 s per start).
add_library(slitmap_core INTERFACE)
target_link_libraries(slitmap_core INTERFACE slitmap_jobs)

# ---- Image module (OpenImageIO, glTF, the atlas/export jobs): loaded by the CLI only for
# atlas, diff, export and run ----
add_library(slitmap_image SHARED src/image/image_io.cpp src/gltf/gltf_export.cpp src/jobs/atlas_job.cpp
  src/jobs/export_job.cpp src/jobs/atlas_parts.cpp src/jobs/textured_scan_job.cpp)
target_link_libraries(slitmap_image PUBLIC slitmap_core OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util
                                    PRIVATE TinyGLTF::TinyGLTF)
target_compile_options(slitmap_image PRIVATE ${SLITMAP_WARNINGS})
set_target_properties(slitmap_image PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The image commands' flag parsing (CLI code), as a module the executable loads.
add_library(slitmap_image_cli MODULE src/cli/image_commands.cpp src/cli/cage_command.cpp src/cli/map_flags.cpp src/cli/args.cpp)
target_link_libraries(slitmap_image_cli PRIVATE slitmap_image)
target_compile_options(slitmap_image_cli PRIVATE ${SLITMAP_WARNINGS})
set_target_properties(slitmap_image_cli PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR} PREFIX "lib")

# ---- Python module (pybind11 from Debian, for Debian's python3 and Blender 3.4) ----
option(SLITMAP_PYTHON "Build the slitmap Python module (needs pybind11-dev, python3-dev)" ON)
# Not in the sanitizer build: an ASan-instrumented module cannot load into Debian's
# uninstrumented python3 (the ASan runtime must come first in the process).
if(SLITMAP_PYTHON AND NOT SLITMAP_FUZZ)
  # Debian's interpreter, not one earlier on PATH (pyenv): Blender runs on it.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3.11 COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
  if(Python_FOUND AND pybind11_FOUND)
    pybind11_add_module(slitmap_python MODULE NO_EXTRAS src/python/module.cpp)
    target_link_libraries(slitmap_python PRIVATE slitmap_image)
    target_compile_options(slitmap_python PRIVATE ${SLITMAP_WARNINGS})
    # Importable as `slitmap` from build/python; installed beside libslitmap_image.so ($ORIGIN).
    set_target_properties(slitmap_python PROPERTIES OUTPUT_NAME slitmap LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python
                          INSTALL_RPATH "$ORIGIN")
    configure_file(src/python/slitmap.pyi ${CMAKE_BINARY_DIR}/python/slitmap.pyi COPYONLY)
    set(SLITMAP_PYTHON_BUILT ON)
    # `cmake --install build --component python` (tools/install_python.sh): the module, its
    # stub and libslitmap_image.so into Debian python3's local site folder, which Blender's
    # Python (the same interpreter) also searches.
    set(SLITMAP_PYTHON_SITE "/usr/local/lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
        CACHE PATH "where `cmake --install --component python` puts the slitmap module")
    set_target_properties(slitmap_image PROPERTIES INSTALL_RPATH "$ORIGIN")
    install(TARGETS slitmap_python slitmap_image LIBRARY DESTINATION ${SLITMAP_PYTHON_SITE} COMPONENT python)
    install(FILES src/python/slitmap.pyi DESTINATION ${SLITMAP_PYTHON_SITE} COMPONENT python)
  else()
    message(STATUS "slitmap: Python module not built (needs pybind11-dev and python3-dev: tools/setup.sh)")
  endif()
endif()

# ---- Command-line tool (thin over the library) ----
add_executable(slitmap src/cli/main.cpp src/cli/args.cpp src/cli/map_flags.cpp src/cli/commands.cpp src/cli/single_thread_env.cpp)
target_link_libraries(slitmap PRIVATE slitmap_core ${CMAKE_DL_LIBS})
add_dependencies(slitmap slitmap_image_cli)
target_compile_options(slitmap PRIVATE ${SLITMAP_WARNINGS})

# ---- Benchmarks (not in the sanitizer build: nothing there runs them) and sample generator ----
if(NOT SLITMAP_FUZZ)
add_executable(slitmap_bench tools/bench_map.cpp src/cli/single_thread_env.cpp)
target_link_libraries(slitmap_bench PRIVATE slitmap_core)
target_compile_options(slitmap_bench PRIVATE ${SLITMAP_WARNINGS})
if(SLITMAP_HAVE_CHOLMOD)
  target_include_directories(slitmap_bench PRIVATE ${CHOLMOD_INCLUDE_DIR})
  target_link_libraries(slitmap_bench PRIVATE ${CHOLMOD_LIBRARY})
  target_compile_definitions(slitmap_bench PRIVATE SLITMAP_HAVE_CHOLMOD=1)
endif()

add_executable(slitmap_quad_stats tools/quad_stats.cpp)
target_link_libraries(slitmap_quad_stats PRIVATE slitmap_displace slitmap_io)
target_compile_options(slitmap_quad_stats PRIVATE ${SLITMAP_WARNINGS})

add_executable(slitmap_bench_layout tools/bench_layout.cpp src/cli/single_thread_env.cpp)
target_link_libraries(slitmap_bench_layout PRIVATE slitmap_image)
target_compile_options(slitmap_bench_layout PRIVATE ${SLITMAP_WARNINGS})

add_executable(slitmap_bench_textures tools/bench_textures.cpp)
target_link_libraries(slitmap_bench_textures PRIVATE slitmap_image OpenImageIO::OpenImageIO)
target_compile_options(slitmap_bench_textures PRIVATE ${SLITMAP_WARNINGS})

add_executable(slitmap_bench_atlas tools/bench_atlas.cpp src/cli/single_thread_env.cpp)
target_link_libraries(slitmap_bench_atlas PRIVATE slitmap_image)
target_compile_options(slitmap_bench_atlas PRIVATE ${SLITMAP_WARNINGS})

endif()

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
