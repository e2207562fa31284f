cmake_minimum_required(VERSION 3.18)
project(rtsss VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

# ---------------------------------------------------------------- the SDK
# Header-only material library: link to rtsss::rtsss and include <rtsss/rtsss.h>.
add_library(rtsss INTERFACE)
add_library(rtsss::rtsss ALIAS rtsss)
target_include_directories(rtsss INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(rtsss INTERFACE cxx_std_17)

# Added by another project with add_subdirectory(): the header-only SDK alone (rtsss::rtsss), with nothing
# to find or build, unless RTSSS_FULL asks for the renderer, its Python extension and the tools as well.
if(NOT CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  option(RTSSS_FULL "Also configure the renderer, the Python extension and the tools under add_subdirectory()" OFF)
  if(NOT RTSSS_FULL)
    return()
  endif()
endif()

set(RTSSS_WARNINGS -Wall -Wextra -Wshadow -Wconversion -Wdouble-promotion)

# AddressSanitizer and UndefinedBehaviorSanitizer over the renderer core, the validation tools and the
# Python extension (bench/sanitize.sh builds and runs it; a UB report aborts, so tests see it).
option(RTSSS_SANITIZE "Build with -fsanitize=address,undefined (bench/sanitize.sh)" OFF)
if(RTSSS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---------------------------------------------------------------- validation tools
add_library(rtsss_validation STATIC src/validation/searchlight.cpp)
target_link_libraries(rtsss_validation PUBLIC rtsss)
set_target_properties(rtsss_validation PROPERTIES POSITION_INDEPENDENT_CODE ON)
find_package(Threads REQUIRED)
target_link_libraries(rtsss_validation PUBLIC Threads::Threads)
target_compile_options(rtsss_validation PRIVATE -Wall -Wextra)

# ---------------------------------------------------------------- renderer core (CPU)
# Needs Embree 3 and TBB. Without them only the SDK (and the validation
# tools) are configured, unless the Python extension is asked for.
# (OFF by default, so that a C++-only build needs no Python or nanobind; pip's build turns it on, pyproject.toml)
option(RTSSS_PYTHON "Build the Python extension" OFF)
option(RTSSS_EXAMPLES "Build the C++ examples (examples/)" OFF)
find_package(embree 3 CONFIG QUIET)
find_package(TBB CONFIG QUIET)
if(embree_FOUND AND TBB_FOUND)
  set(RTSSS_HAVE_RENDERER ON)
elseif(RTSSS_PYTHON OR RTSSS_EXAMPLES)
  message(FATAL_ERROR "the rtsss renderer needs Embree 3 and TBB (Debian: apt-get install libembree-dev libtbb-dev; "
                      "./rtsss.sh setup installs them). For the header-only SDK alone, configure without "
                      "RTSSS_PYTHON and RTSSS_EXAMPLES.")
else()
  set(RTSSS_HAVE_RENDERER OFF)
  message(STATUS "rtsss: Embree 3 / TBB not found: the header SDK only (no renderer core)")
endif()

if(RTSSS_HAVE_RENDERER)
add_library(rtsss_render STATIC src/render/scene_data.cpp src/render/embree_tracer.cpp src/render/render.cpp
            src/render/bvh.cpp src/render/cwbvh.cpp src/render/scene_input.cpp src/render/option_table.cpp)
target_link_libraries(rtsss_render PUBLIC rtsss embree TBB::tbb)
target_include_directories(rtsss_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
set_target_properties(rtsss_render PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(rtsss_render PRIVATE -Wall -Wextra)

# Benchmark and cross-check code (tracing throughput against a bare Embree
# loop, GPU-BVH agreement): not part of the renderer core.
add_library(rtsss_bench STATIC src/bench/bench_trace.cpp)
target_link_libraries(rtsss_bench PUBLIC rtsss_render)
set_target_properties(rtsss_bench PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(rtsss_bench PRIVATE -Wall -Wextra)

# ---------------------------------------------------------------- CUDA backend
# Built when nvcc is found (and RTSSS_CUDA is not OFF); otherwise a stub that
# reports the backend unavailable, so CPU-only machines build and test as usual.
option(RTSSS_CUDA "Build the CUDA backend when a CUDA compiler is found" ON)
include(CheckLanguage)
if(RTSSS_CUDA)
  check_language(CUDA)
endif()
if(RTSSS_CUDA AND CMAKE_CUDA_COMPILER)
  enable_language(CUDA)
  set(CMAKE_CUDA_STANDARD 17)
  set(CMAKE_CUDA_STANDARD_REQUIRED ON)
  if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES OR CMAKE_CUDA_ARCHITECTURES STREQUAL "52")
    set(CMAKE_CUDA_ARCHITECTURES 80 90)
  endif()
  find_package(CUDAToolkit REQUIRED)
  add_library(rtsss_cuda STATIC src/cuda/render_cuda.cu src/cuda/render_cuda_cwbvh.cu src/cuda/render_cuda_glass.cu
              src/cuda/render_cuda_cwbvh_glass.cu)
  target_link_libraries(rtsss_cuda PUBLIC rtsss CUDA::cudart_static)
  option(RTSSS_CUDA_FAST_MATH "Compile the CUDA backend with --use_fast_math" ON)
  target_compile_options(rtsss_cuda PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr -lineinfo>)
  if(RTSSS_CUDA_FAST_MATH)
    target_compile_options(rtsss_cuda PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--use_fast_math>)
  endif()
  # 128 registers: the megakernel wants 255, which leaves 8 warps per SM; capped at
  # 128 it spills a little but runs 16, and frames are 1.3-1.5x faster
  # (bench/RESULTS.md, measured against 96, 168 and no cap).
  set(RTSSS_CUDA_MAXRREGCOUNT "128" CACHE STRING "Register cap per thread for the CUDA kernels (empty or 0: none)")
  if(RTSSS_CUDA_MAXRREGCOUNT)
    target_compile_options(rtsss_cuda PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:-maxrregcount=${RTSSS_CUDA_MAXRREGCOUNT}>)
  endif()
  # Extra nvcc flags for the backend (a ;-list), for build variants timed side by side (bench/device_ab.sh).
  set(RTSSS_CUDA_FLAGS "" CACHE STRING "Extra nvcc flags for the CUDA backend")
  if(RTSSS_CUDA_FLAGS)
    target_compile_options(rtsss_cuda PRIVATE "$<$<COMPILE_LANGUAGE:CUDA>:${RTSSS_CUDA_FLAGS}>")
  endif()
  message(STATUS "rtsss: CUDA backend enabled (${CMAKE_CUDA_COMPILER}, architectures ${CMAKE_CUDA_ARCHITECTURES})")
else()
  add_library(rtsss_cuda STATIC src/cuda/render_cuda_stub.cpp)
  target_link_libraries(rtsss_cuda PUBLIC rtsss)
  message(STATUS "rtsss: no CUDA compiler, CUDA backend disabled")
endif()
set_target_properties(rtsss_cuda PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The backend uses the scene representation and BVH builder of the renderer core.
target_link_libraries(rtsss_cuda PUBLIC rtsss_render)

# ---------------------------------------------------------------- C++ examples
if(RTSSS_EXAMPLES)
  add_executable(render_sphere examples/render_sphere.cpp)
  target_link_libraries(render_sphere PRIVATE rtsss_render)
  target_compile_options(render_sphere PRIVATE ${RTSSS_WARNINGS})
endif()
endif()  # RTSSS_HAVE_RENDERER

# ---------------------------------------------------------------- Python extension
if(RTSSS_PYTHON)
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
  if(NOT nanobind_DIR)
    execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                    OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_DIR)
  endif()
  find_package(nanobind CONFIG REQUIRED)
  nanobind_add_module(_core NB_STATIC src/python/module.cpp src/python/kernels.cpp src/python/render_binding.cpp src/python/scene_dict.cpp)
  target_link_libraries(_core PRIVATE rtsss rtsss_validation rtsss_render rtsss_bench rtsss_cuda)
  install(TARGETS _core LIBRARY DESTINATION rtsss COMPONENT python)
endif()

# ---------------------------------------------------------------- the SDK's tests and its install
# ctest: every header compiles and every public function runs (tests/cpp/all_headers.cpp; pytest runs the
# same file with more flag sets, and under nvcc, in tests/test_compile.py).
option(RTSSS_TESTS "Build the SDK's C++ test for ctest" ON)
if(RTSSS_TESTS)
  enable_testing()
  add_executable(rtsss_sdk_test tests/cpp/all_headers.cpp)
  target_link_libraries(rtsss_sdk_test PRIVATE rtsss)
  target_compile_options(rtsss_sdk_test PRIVATE ${RTSSS_WARNINGS})
  add_test(NAME rtsss_sdk COMMAND rtsss_sdk_test)
endif()

# `cmake --install BUILD --component sdk`: the headers and a package for find_package(rtsss), whose target
# is rtsss::rtsss, as with add_subdirectory.
install(DIRECTORY include/rtsss DESTINATION include COMPONENT sdk)
install(TARGETS rtsss EXPORT rtsssTargets COMPONENT sdk)
install(EXPORT rtsssTargets NAMESPACE rtsss:: DESTINATION lib/cmake/rtsss COMPONENT sdk)
include(CMakePackageConfigHelpers)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/rtsssConfigVersion.cmake VERSION ${PROJECT_VERSION}
                                 COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/rtsssConfig.cmake
     "include(\"\${CMAKE_CURRENT_LIST_DIR}/rtsssTargets.cmake\")\n")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rtsssConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/rtsssConfigVersion.cmake
        DESTINATION lib/cmake/rtsss COMPONENT sdk)
