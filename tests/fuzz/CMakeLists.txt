# libFuzzer harnesses, one per reader of user files (docs/testing.md). Built only with
# CICADA_FUZZ=ON (clang); .ci/fuzz runs each from its committed corpus under corpus/<target>/.
# The harnesses compile the readers' own sources rather than link the whole runtime and
# numerics libraries: the fuzz stage builds five files, not sixty.
set(rt ${PROJECT_SOURCE_DIR}/core/runtime)
set(nu ${PROJECT_SOURCE_DIR}/core/numerics)
add_library(cicada_fuzz_readers STATIC
  ${rt}/src/config/diagnostics.cpp ${rt}/src/config/json_document.cpp ${rt}/src/results/csv.cpp ${nu}/src/io/table.cpp ${nu}/src/learning/rbf_network.cpp)
target_include_directories(cicada_fuzz_readers PUBLIC ${rt}/include ${nu}/include)
target_link_libraries(cicada_fuzz_readers PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen)
foreach(target config csv rbf_model)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE cicada_fuzz_readers)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# The FMU model-description reader: its one source and pugixml (when libpugixml-dev is absent,
# cicada_fmi is not built either).
find_package(pugixml QUIET)
if(TARGET pugixml::pugixml)
  add_executable(fuzz_model_description fuzz_model_description.cpp ${PROJECT_SOURCE_DIR}/core/fmi/src/model_description.cpp)
  target_include_directories(fuzz_model_description PRIVATE ${PROJECT_SOURCE_DIR}/core/fmi/include)
  target_link_libraries(fuzz_model_description PRIVATE pugixml::pugixml)
  target_link_options(fuzz_model_description PRIVATE -fsanitize=fuzzer)
endif()
