cmake_minimum_required(VERSION 3.18)
# The version is written once, in python/railvib/version.py (the Python package and its
# metadata read it there too). Hard-coded name: ${SKBUILD_PROJECT_NAME} is empty in a plain
# CMake run.
file(STRINGS "${CMAKE_CURRENT_LIST_DIR}/python/railvib/version.py" RAILVIB_VERSION_LINE
     REGEX "^__version__ = \"[0-9]+\\.[0-9]+\\.[0-9]+\"")
string(REGEX REPLACE "^__version__ = \"([0-9.]+)\".*$" "\\1" RAILVIB_VERSION "${RAILVIB_VERSION_LINE}")
if(NOT RAILVIB_VERSION MATCHES "^[0-9]+\\.[0-9]+\\.[0-9]+$")
  message(FATAL_ERROR "railvib: no __version__ = \"X.Y.Z\" line in python/railvib/version.py")
endif()
project(railvib VERSION ${RAILVIB_VERSION} LANGUAGES CXX)

include(GNUInstallDirs)

# Top level: configured on its own (or by scikit-build-core), not through add_subdirectory()
# from another project, whose build should not get our tests or install rules.
# (PROJECT_IS_TOP_LEVEL would say the same but needs CMake 3.21.)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(RAILVIB_TOP_LEVEL ON)
else()
  set(RAILVIB_TOP_LEVEL OFF)
endif()

find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(Threads REQUIRED)

# The engine: header-only C++17 on Eigen. Both the Python extension and the C++ test
# executable link this one target; another CMake project can do the same through
# add_subdirectory() or, from an installed copy, find_package(railvib CONFIG) and
# railvib::railvib (examples/cpp).
add_library(railvib INTERFACE)
add_library(railvib::railvib ALIAS railvib)
target_include_directories(railvib INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(railvib INTERFACE Eigen3::Eigen Threads::Threads)
target_compile_features(railvib INTERFACE cxx_std_17)
# Plain complex multiplication: without this flag g++ calls __muldc3 (C99 Annex G inf/NaN
# recovery) for every complex product, 2-3x slower in the ground kernels. Fortran rules keep
# the scaled (Smith) division, which the thin-layer eigen-refinement needs at its extreme
# scales; -fcx-limited-range (naive division too) lost it precision.
# GCC only: Clang does not know the flag (and rejects it). The generator expression is
# evaluated in the consumer's build, so an installed copy passes it on to GCC consumers only.
target_compile_options(railvib INTERFACE $<$<CXX_COMPILER_ID:GNU>:-fcx-fortran-rules>)

# -march=native is opt-in: a binary built with it dies on an older CPU. The Makefile turns it
# on (the machine that builds is the one that runs); `pip install .` stays portable. It
# applies to this build (the extension, the tests) and is not passed on to consumers of an
# installed copy.
option(RAILVIB_NATIVE "Compile for the build machine's CPU (-march=native)" OFF)
if(RAILVIB_NATIVE)
  target_compile_options(railvib INTERFACE
    $<BUILD_INTERFACE:$<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-march=native>>)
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
  # The wheel gets the extension only (into the package railvib/), never the headers.
  install(TARGETS _core DESTINATION railvib)
endif()

# Installing the engine for other CMake projects: the headers, the exported target
# railvib::railvib and its package files. On by default for a plain top-level build only:
# under scikit-build-core every install() lands in the wheel, and a project that pulls us
# in with add_subdirectory() decides for itself what it installs.
if(RAILVIB_TOP_LEVEL AND NOT SKBUILD)
  set(RAILVIB_INSTALL_DEFAULT ON)
else()
  set(RAILVIB_INSTALL_DEFAULT OFF)
endif()
option(RAILVIB_INSTALL "Install the headers and the CMake package railvib::railvib" ${RAILVIB_INSTALL_DEFAULT})
if(RAILVIB_INSTALL)
  include(CMakePackageConfigHelpers)
  # Header-only, hence architecture-independent: share/, not lib/.
  set(RAILVIB_INSTALL_CMAKEDIR ${CMAKE_INSTALL_DATADIR}/cmake/railvib)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include/railvib
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          FILES_MATCHING PATTERN "*.hpp")
  install(TARGETS railvib EXPORT railvibTargets)
  install(EXPORT railvibTargets NAMESPACE railvib:: DESTINATION ${RAILVIB_INSTALL_CMAKEDIR})
  configure_package_config_file(cmake/railvibConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/railvibConfig.cmake
    INSTALL_DESTINATION ${RAILVIB_INSTALL_CMAKEDIR})
  # SameMinorVersion: before 1.0 a minor release may change the C++ API (the 0.y rule of
  # semantic versioning), so a request for 0.1 accepts 0.1.x only, not 0.2; SameMajorVersion
  # would promise 0.1 -> 0.9 compatibility that nobody keeps. Revisit at 1.0.
  # ARCH_INDEPENDENT: no binaries, so a 64-bit copy serves a 32-bit consumer too.
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/railvibConfigVersion.cmake
    VERSION ${PROJECT_VERSION}
    COMPATIBILITY SameMinorVersion
    ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/railvibConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/railvibConfigVersion.cmake
          DESTINATION ${RAILVIB_INSTALL_CMAKEDIR})
endif()

# The C++ tests: at top level when BUILD_TESTING (CTest's switch, default ON; off for the
# wheel, pyproject.toml); from a parent project only if it asks with RAILVIB_BUILD_TESTS.
option(RAILVIB_BUILD_TESTS "Build the C++ tests even when railvib is not the top-level project" OFF)
if(RAILVIB_TOP_LEVEL)
  include(CTest)
endif()
if((RAILVIB_TOP_LEVEL AND BUILD_TESTING) OR RAILVIB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
