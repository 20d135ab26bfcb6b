cmake_minimum_required(VERSION 3.22)
project(kinedyn LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# ccache, when installed, makes rebuilds in other build directories and worktrees cheap (the
# Makefile sets CCACHE_BASEDIR and CCACHE_NOHASHDIR so that paths do not split the cache).
find_program(KINEDYN_CCACHE ccache)
if(KINEDYN_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${KINEDYN_CCACHE})
endif()

# Debug information as line tables only (-g1): enough for sanitizer and profiler stack traces
# (file:line), a fifth of the disk.  Full -g made each test binary 60 MB (110 MB under ASan) and a
# clean clone's three build trees ~10 GB; a CI run once failed linking them on a full disk.
# Compile options come after CMAKE_CXX_FLAGS_<CONFIG> on the command line, so this -g1 wins.
add_compile_options($<$<CONFIG:Debug,RelWithDebInfo>:-g1>)

option(KINEDYN_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(KINEDYN_PYTHON "Build the pybind11 module" ON)
option(KINEDYN_BENCH "Build the Google Benchmark binaries" ON)

if(KINEDYN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# libFuzzer targets (fuzz/, make fuzz): clang only; every library gets coverage + ASan + UBSan.
option(KINEDYN_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(KINEDYN_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)

# GLM (header only, Debian's libglm-dev): double-precision vectors and quaternions throughout.
add_library(kinedyn_glm INTERFACE)
target_compile_definitions(kinedyn_glm INTERFACE GLM_FORCE_CTOR_INIT GLM_ENABLE_EXPERIMENTAL)

set(KINEDYN_WARNINGS -Wall -Wextra -Wshadow -Wnon-virtual-dtor -Wno-missing-field-initializers)

# ---- the simulation core: no network code -----------------------------------------------
file(GLOB_RECURSE KINEDYN_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/server/core/*.cpp)
# The checkout's paths go into one generated source file, not a compile definition: an absolute
# path in the flags of every translation unit would defeat ccache across clones and worktrees.
set(KINEDYN_CONFIGURED_DATA_DIR ${CMAKE_SOURCE_DIR}/data)
set(KINEDYN_DATA_DIR_CONFIG ${CMAKE_BINARY_DIR}/generated/data_dir_config.cpp)
configure_file(${CMAKE_SOURCE_DIR}/server/core/common/data_dir_config.cpp.in ${KINEDYN_DATA_DIR_CONFIG} @ONLY)
add_library(kinedyn_core STATIC ${KINEDYN_CORE_SOURCES} ${KINEDYN_DATA_DIR_CONFIG})
target_include_directories(kinedyn_core PUBLIC ${CMAKE_SOURCE_DIR}/server)
target_link_libraries(kinedyn_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json kinedyn_glm Threads::Threads)
target_compile_options(kinedyn_core PRIVATE ${KINEDYN_WARNINGS})
# The cloth frame (issue 6's 50 µs skirt goal) is small-vector arithmetic that -O3 inlines
# and vectorises further than the build type's -O2.  -fno-math-errno: std::sqrt is then the
# bare instruction, without the errno check and call for negative inputs (same values).
# cloth_surface.cpp and edge_length_control.cpp also get -fno-trapping-math: the code does not trap on floating-point
# exceptions, so the compiler may evaluate both sides of a select (a comparison, a division
# whose result is discarded), which is what lets its lane loops be vectorised.  It changes
# no value (no reassociation, no contraction); on the other hot files it made branches into
# selects that cost more instructions than they saved (tools/cloth_callgrind.sh).
foreach(f cloth_forces cloth_integrator stretch_constraint cloth_collision normal_control
          edge_length_control pn_triangle cloth_surface)
  set_source_files_properties(${CMAKE_SOURCE_DIR}/server/core/cloth/${f}.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno")
endforeach()
foreach(f cloth_surface edge_length_control)
  set_property(SOURCE ${CMAKE_SOURCE_DIR}/server/core/cloth/${f}.cpp APPEND PROPERTY COMPILE_OPTIONS "-fno-trapping-math")
endforeach()
# The joint angles' sines and cosines, vectorised (issue 2's FK goal), and the FK passes.
foreach(f math/sin_cos)
  set_source_files_properties(${CMAKE_SOURCE_DIR}/server/core/${f}.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno")
endforeach()

# ---- tests: one GoogleTest binary per tests/cpp/test_*.cpp ------------------------------
enable_testing()
include(GoogleTest)
file(GLOB KINEDYN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/cpp/test_*.cpp)
foreach(src ${KINEDYN_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE kinedyn_core GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${KINEDYN_WARNINGS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()
# The allocator trimmer is the server's (server/app), with the log it writes, in every build
# (the sanitizer builds have no server).
target_sources(test_allocator_trimmer PRIVATE ${CMAKE_SOURCE_DIR}/server/app/allocator_policy.cpp
                                              ${CMAKE_SOURCE_DIR}/server/net/log.cpp)

# ---- benchmarks -----------------------------------------------------------------------------
if(KINEDYN_BENCH AND NOT KINEDYN_SANITIZE)
  find_package(benchmark REQUIRED)
  file(GLOB KINEDYN_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/server/bench/bench_*.cpp)
  foreach(src ${KINEDYN_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE kinedyn_core benchmark::benchmark_main)
    target_compile_options(${name} PRIVATE ${KINEDYN_WARNINGS} -O3)
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  endforeach()
endif()

# ---- Python bindings: kinedyn._core, written next to the pure-Python package --------------
if(KINEDYN_PYTHON)
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pybind11; print(pybind11.get_cmake_dir())"
                  OUTPUT_VARIABLE pybind11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
  find_package(pybind11 2.12 CONFIG REQUIRED)
  file(GLOB KINEDYN_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bindings/*.cpp)
  pybind11_add_module(_core ${KINEDYN_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE kinedyn_core)
  target_compile_options(_core PRIVATE ${KINEDYN_WARNINGS})
  set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_SOURCE_DIR}/clients/python/kinedyn)
endif()

# ==== the animation server: wire contract, gRPC service, kinedyn-server (issue 7) ===========
# proto/kinedyn/v1/*.proto → C++ (protoc + grpc_cpp_plugin) and Python stubs (grpcio-tools in
# the venv, into clients/python/kinedyn/_proto/); server/net → kinedyn_net; server/app →
# kinedyn-server.  Skipped in sanitizer builds (make test-asan runs the C++ tests; the server's
# tests are end to end from pytest) unless KINEDYN_SERVER_SANITIZE asks for an ASan server, to
# run those tests against: KINEDYN_SERVER_BIN=<asan build>/kinedyn-server pytest ...
option(KINEDYN_SERVER "Build the gRPC animation server" ON)
option(KINEDYN_SERVER_SANITIZE "Also build the server in a sanitizer build" OFF)
if(KINEDYN_SERVER AND (NOT KINEDYN_SANITIZE OR KINEDYN_SERVER_SANITIZE))
  # Debian's protobuf 3.21 ships no CMake config: module mode.  gRPC's config provides
  # gRPC::grpc++, gRPC::grpc++_reflection and gRPC::grpc_cpp_plugin.
  find_package(Protobuf REQUIRED)
  find_package(gRPC CONFIG REQUIRED)

  set(KINEDYN_PROTO_DIR ${CMAKE_SOURCE_DIR}/proto)
  file(GLOB KINEDYN_PROTOS CONFIGURE_DEPENDS ${KINEDYN_PROTO_DIR}/kinedyn/v1/*.proto)
  set(KINEDYN_PROTO_GEN ${CMAKE_BINARY_DIR}/proto_gen)
  set(KINEDYN_PROTO_SOURCES)
  foreach(proto ${KINEDYN_PROTOS})
    get_filename_component(stem ${proto} NAME_WE)
    set(out ${KINEDYN_PROTO_GEN}/kinedyn/v1/${stem})
    add_custom_command(
      OUTPUT ${out}.pb.cc ${out}.pb.h ${out}.grpc.pb.cc ${out}.grpc.pb.h
      COMMAND ${CMAKE_COMMAND} -E make_directory ${KINEDYN_PROTO_GEN}
      COMMAND protobuf::protoc -I${KINEDYN_PROTO_DIR} --cpp_out=${KINEDYN_PROTO_GEN}
              --grpc_out=${KINEDYN_PROTO_GEN}
              --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin> ${proto}
      DEPENDS ${proto} ${KINEDYN_PROTOS}
      COMMENT "protoc ${stem}.proto"
      VERBATIM)
    list(APPEND KINEDYN_PROTO_SOURCES ${out}.pb.cc ${out}.grpc.pb.cc)
  endforeach()
  add_library(kinedyn_proto STATIC ${KINEDYN_PROTO_SOURCES})
  target_include_directories(kinedyn_proto PUBLIC ${KINEDYN_PROTO_GEN})
  target_link_libraries(kinedyn_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)

  file(GLOB KINEDYN_NET_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/server/net/*.cpp)
  add_library(kinedyn_net STATIC ${KINEDYN_NET_SOURCES})
  # Whole archive: animation.pb.cc holds only the service's descriptor, which nothing references
  # by symbol but server reflection needs registered (CMake >= 3.24, bookworm has 3.25).
  target_link_libraries(kinedyn_net PUBLIC kinedyn_core "$<LINK_LIBRARY:WHOLE_ARCHIVE,kinedyn_proto>"
                                           gRPC::grpc++ gRPC::grpc++_reflection)
  target_compile_options(kinedyn_net PRIVATE ${KINEDYN_WARNINGS})

  file(GLOB KINEDYN_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/server/app/*.cpp)
  add_executable(kinedyn-server ${KINEDYN_APP_SOURCES})
  target_link_libraries(kinedyn-server PRIVATE kinedyn_net)
  target_compile_options(kinedyn-server PRIVATE ${KINEDYN_WARNINGS})
  set_target_properties(kinedyn-server PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

  # kinedyn-replay: re-runs a --record command log without the network (net/replay.hpp).
  add_executable(kinedyn-replay ${CMAKE_SOURCE_DIR}/server/replay/main.cpp)
  target_link_libraries(kinedyn-replay PRIVATE kinedyn_net)
  target_compile_options(kinedyn-replay PRIVATE ${KINEDYN_WARNINGS})
  set_target_properties(kinedyn-replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

  # The world benchmark also measures frame encoding (server/net, no network).
  if(TARGET bench_world)
    target_link_libraries(bench_world PRIVATE kinedyn_net)
  endif()

  # Python stubs for the tests and clients (gitignored, regenerated when a .proto changes).
  if(Python_EXECUTABLE)
    set(KINEDYN_PY_PROTO ${CMAKE_SOURCE_DIR}/clients/python/kinedyn/_proto)
    add_custom_command(
      OUTPUT ${CMAKE_BINARY_DIR}/python_stubs.stamp
      COMMAND ${Python_EXECUTABLE} ${KINEDYN_PROTO_DIR}/generate_python.py
              --proto-dir ${KINEDYN_PROTO_DIR} --out ${KINEDYN_PY_PROTO}
      COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_BINARY_DIR}/python_stubs.stamp
      DEPENDS ${KINEDYN_PROTOS} ${KINEDYN_PROTO_DIR}/generate_python.py
      COMMENT "Python stubs → clients/python/kinedyn/_proto"
      VERBATIM)
    add_custom_target(kinedyn_python_stubs ALL DEPENDS ${CMAKE_BINARY_DIR}/python_stubs.stamp)
  endif()
endif()
# ==== end of the animation server block ======================================================

if(KINEDYN_FUZZ)
  add_subdirectory(fuzz)
endif()
