# adhuc_embed_kernels(OUTPUT file.cpp SOURCES a.cl b.cl SHARED_HEADER abi.h)
#
# Writes one C++ file holding every OpenCL source as a string, so the library
# needs no kernel files at run time. A line `#include "adhuc/kernel_abi.h"` in
# a .cl file is replaced by that header's text: the device sees exactly the
# constants and layouts the host was compiled with.
set(ADHUC_EMBED_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/embed_kernels_script.cmake)

function(adhuc_embed_kernels)
  cmake_parse_arguments(ARG "" "OUTPUT;SHARED_HEADER" "SOURCES" ${ARGN})
  string(REPLACE ";" "|" sources_arg "${ARG_SOURCES}")
  add_custom_command(
    OUTPUT ${ARG_OUTPUT}
    COMMAND ${CMAKE_COMMAND} "-DOUTPUT=${ARG_OUTPUT}" "-DSOURCES=${sources_arg}"
            "-DSHARED_HEADER=${ARG_SHARED_HEADER}" -P ${ADHUC_EMBED_SCRIPT}
    DEPENDS ${ARG_SOURCES} ${ARG_SHARED_HEADER} ${ADHUC_EMBED_SCRIPT}
    COMMENT "Embedding OpenCL kernels"
    VERBATIM)
endfunction()

# adhuc_embed_text(OUTPUT file.cpp INPUT data.json FUNCTION name)
#
# Writes `const std::string& adhuc::name()` returning the file's text: data
# the library ships (the default HOG model) without files at run time.
set(ADHUC_EMBED_TEXT_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/embed_text_script.cmake)

function(adhuc_embed_text)
  cmake_parse_arguments(ARG "" "OUTPUT;INPUT;FUNCTION" "" ${ARGN})
  add_custom_command(
    OUTPUT ${ARG_OUTPUT}
    COMMAND ${CMAKE_COMMAND} "-DOUTPUT=${ARG_OUTPUT}" "-DINPUT=${ARG_INPUT}"
            "-DFUNCTION=${ARG_FUNCTION}" -P ${ADHUC_EMBED_TEXT_SCRIPT}
    DEPENDS ${ARG_INPUT} ${ADHUC_EMBED_TEXT_SCRIPT}
    COMMENT "Embedding ${ARG_INPUT}"
    VERBATIM)
endfunction()
