cmake_minimum_required(VERSION 3.18)
# Hard-coded name: ${SKBUILD_PROJECT_NAME} is empty in a plain CMake run.
project(railvib VERSION 0.1.0 LANGUAGES CXX)

find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(Threads REQUIRED)

# The engine: header-only C++17 on Eigen. Both the Python extension and the C++ test
# executable link this one target; another CMake project can do the same through
# add_subdirectory() and railvib::railvib.
add_library(railvib INTERFACE)
add_library(railvib::railvib ALIAS railvib)
target_include_directories(railvib INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(railvib INTERFACE Eigen3::Eigen Threads::Threads)
target_compile_features(railvib INTERFACE cxx_std_17)
# Plain complex multiplication: without this flag g++ calls __muldc3 (C99 Annex G inf/NaN
# recovery) for every complex product, 2-3x slower in the ground kernels. Fortran rules keep
# the scaled (Smith) division, which the thin-layer eigen-refinement needs at its extreme
# scales; -fcx-limited-range (naive division too) lost it precision.
target_compile_options(railvib INTERFACE -fcx-fortran-rules)

# -march=native is opt-in only: a binary built with it dies on an older CPU.
option(RAILVIB_NATIVE "Compile for the build machine's CPU (-march=native)" OFF)
if(RAILVIB_NATIVE)
  target_compile_options(railvib INTERFACE -march=native)
endif()

if(SKBUILD)
  find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB RAILVIB_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bindings/*.cpp)
  pybind11_add_module(_core ${RAILVIB_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE railvib)
  # Optional: load frequencies in parallel when a caller asks for threads > 1.
  find_package(OpenMP COMPONENTS CXX)
  if(OpenMP_CXX_FOUND)
    target_link_libraries(_core PRIVATE OpenMP::OpenMP_CXX)
  endif()
  install(TARGETS _core DESTINATION railvib)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests/cpp)
endif()
