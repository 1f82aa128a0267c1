file(GLOB RAILVIB_CPP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(railvib_cpp_tests ${RAILVIB_CPP_TEST_SOURCES})
target_link_libraries(railvib_cpp_tests PRIVATE railvib::railvib)
# GCC/Clang spelling; other compilers get their default warnings.
target_compile_options(railvib_cpp_tests PRIVATE "$<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-Wall;-Wextra>")
# GCC 12's AVX/AVX-512 intrinsics declare their undefined vectors as `__m256d __Y = __Y;`,
# which -Wmaybe-uninitialized reports wherever Eigen inlines them (hundreds of lines from a
# -march=native build, none about railvib's code): silenced for that build only.
if(RAILVIB_NATIVE)
  target_compile_options(railvib_cpp_tests PRIVATE "$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>")
endif()
add_test(NAME railvib_cpp_tests COMMAND railvib_cpp_tests)
# The umbrella header railvib/railvib.hpp names every public header (all but detail/).
add_test(NAME railvib_umbrella_header_complete
         COMMAND ${CMAKE_COMMAND} -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/cpp/include
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_umbrella_header.cmake)
