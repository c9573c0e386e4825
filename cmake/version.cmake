# Writes the version source (DST) from its template (SRC) with the current `git describe` of
# the source tree (ROOT), at every build, replacing DST only when the text changed: outputs
# name the commit the binaries were built from, also when a build follows a commit without a
# new cmake configure (only version.cpp is then recompiled and the programs relinked).
set(RBC_GIT_DESCRIBE "unknown")
if(GIT_EXECUTABLE)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --tags
                  WORKING_DIRECTORY ${ROOT}
                  OUTPUT_VARIABLE RBC_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET)
  if(NOT RBC_GIT_DESCRIBE)
    set(RBC_GIT_DESCRIBE "unknown")
  endif()
endif()
configure_file(${SRC} ${DST}.tmp @ONLY)
file(COPY_FILE ${DST}.tmp ${DST} ONLY_IF_DIFFERENT)
file(REMOVE ${DST}.tmp)
