# libFuzzer targets (make fuzz; fuzz/README.md).  Configured only with -DKINEDYN_FUZZ=ON and
# clang: the top level compiles everything with coverage, ASan and UBSan.  The file formats'
# sources form their own library, so the parser targets build without the simulation; the
# request layer adds the rest of the core and server/net.  kinedyn_core and kinedyn_net
# themselves are not built here.
set(KINEDYN_FUZZ_FORMAT_SOURCES)
foreach(dir common math model kinematics motion action)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/server/core/${dir}/*.cpp)
  list(APPEND KINEDYN_FUZZ_FORMAT_SOURCES ${srcs})
endforeach()
foreach(f obj_import cloth_model body_frame)
  list(APPEND KINEDYN_FUZZ_FORMAT_SOURCES ${CMAKE_SOURCE_DIR}/server/core/cloth/${f}.cpp)
endforeach()
set(KINEDYN_FUZZ_REST_SOURCES ${KINEDYN_CORE_SOURCES})
list(REMOVE_ITEM KINEDYN_FUZZ_REST_SOURCES ${KINEDYN_FUZZ_FORMAT_SOURCES})

add_library(kinedyn_fuzz_formats STATIC ${KINEDYN_FUZZ_FORMAT_SOURCES} ${KINEDYN_DATA_DIR_CONFIG})
target_include_directories(kinedyn_fuzz_formats PUBLIC ${CMAKE_SOURCE_DIR}/server)
target_link_libraries(kinedyn_fuzz_formats PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
                                                  kinedyn_glm Threads::Threads)

set(KINEDYN_FUZZ_PARSERS bvh deepmimic_character deepmimic_motion model_json keyframed_action
                         clip_json obj_garment retarget_map)
foreach(t ${KINEDYN_FUZZ_PARSERS})
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE kinedyn_fuzz_formats)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endforeach()

if(TARGET kinedyn_proto)
  add_library(kinedyn_fuzz_server STATIC ${KINEDYN_FUZZ_REST_SOURCES} ${KINEDYN_NET_SOURCES})
  target_link_libraries(kinedyn_fuzz_server PUBLIC kinedyn_fuzz_formats kinedyn_proto gRPC::grpc++)

  add_executable(fuzz_requests fuzz_requests.cpp)
  target_link_libraries(fuzz_requests PRIVATE kinedyn_fuzz_server)
  target_link_options(fuzz_requests PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_requests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

  add_executable(fuzz_request_seeds request_seeds.cpp)
  target_link_libraries(fuzz_request_seeds PRIVATE kinedyn_proto kinedyn_fuzz_formats)
  set_target_properties(fuzz_request_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()

# The regression test of tests/cpp, built here too (formats only), to check a fix with the
# sanitizers without a second compile of the core.  Not built by `make fuzz`.
add_executable(fuzz_regressions_test ${CMAKE_SOURCE_DIR}/tests/cpp/test_fuzz_regressions.cpp)
target_link_libraries(fuzz_regressions_test PRIVATE kinedyn_fuzz_formats GTest::gtest_main)
set_target_properties(fuzz_regressions_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
