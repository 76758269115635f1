# Writes build_provenance.hpp: the cicada version, the build commit (`git describe --always
# --dirty` of the source tree, "unknown" outside git) and the compiler. Run at every build (not
# only at configure) so that a rebuild after a commit names the new one; the file is rewritten only
# when its text changes, so that nothing recompiles otherwise.
# Arguments: SOURCE_DIR, OUT, VERSION, COMPILER_ID, COMPILER_VERSION.
set(commit "unknown")
find_package(Git QUIET)
if(GIT_FOUND)
  # Only the source tree's own repository: a tarball unpacked inside another one is "unknown".
  execute_process(COMMAND "${GIT_EXECUTABLE}" rev-parse --show-toplevel WORKING_DIRECTORY "${SOURCE_DIR}"
                  OUTPUT_VARIABLE top RESULT_VARIABLE top_rc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(top_rc EQUAL 0)
    get_filename_component(top "${top}" REALPATH)
    get_filename_component(src "${SOURCE_DIR}" REALPATH)
  endif()
  if(top_rc EQUAL 0 AND top STREQUAL src)
    execute_process(COMMAND "${GIT_EXECUTABLE}" describe --always --dirty WORKING_DIRECTORY "${SOURCE_DIR}"
                    OUTPUT_VARIABLE described RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(rc EQUAL 0 AND NOT described STREQUAL "")
      set(commit "${described}")
    endif()
  endif()
endif()
set(text "// Generated at build time by core/runtime/build_provenance.cmake: do not edit.
#pragma once
#define CICADA_VERSION_TEXT \"${VERSION}\"
#define CICADA_BUILD_COMMIT \"${commit}\"
#define CICADA_COMPILER_ID \"${COMPILER_ID}\"
#define CICADA_COMPILER_VERSION \"${COMPILER_VERSION}\"
")
set(old "")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
