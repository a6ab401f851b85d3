# Run at every build (cmake -P): writes the git revision of the source tree into
# version.cpp, with "-dirty" when tracked files differ from HEAD. configure_file leaves
# the file untouched when the text is the same, so an unchanged revision rebuilds nothing.
# Inputs: SOURCE_DIR (the repository), INPUT (version.cpp.in), OUTPUT (version.cpp).
execute_process(COMMAND git describe --always --dirty --abbrev=7
                WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE MICE_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT MICE_GIT_REVISION)
  set(MICE_GIT_REVISION "unknown")
endif()
configure_file(${INPUT} ${OUTPUT} @ONLY)
