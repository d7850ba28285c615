# clshade_embed(<output header> <files...>)
# Generates a header that holds each file as a raw string literal, so kernels and scenes stay
# real files in the tree. The header is regenerated whenever one of the files changes.
function(clshade_embed output)
  set(inputs)
  foreach(f ${ARGN})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  endforeach()
  string(REPLACE ";" "|" inputs_arg "${inputs}")
  add_custom_command(OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${output} "-DINPUTS=${inputs_arg}" -P ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/embed_run.cmake
    DEPENDS ${inputs} ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/embed_run.cmake
    COMMENT "Embedding ${ARGN}"
    VERBATIM)
endfunction()
