# strideplan_stable_headers(<imported target> <name>): when the target's include directories lie
# in a temporary build environment (pip's isolated `pip-build-env-*`, a fresh path on every
# `pip install`), copy its headers to <build dir>/_deps/<name>/include, rewriting only files whose
# content changed, and point the target there. The compile commands and the headers' timestamps
# then stay the same from one pip build to the next, so a second `pip install ".[extra]"` reuses
# the objects of the first (pyproject.toml keeps the build folder) instead of compiling the whole
# extension again.
function(strideplan_stable_headers target name)
  if(NOT TARGET ${target})
    return()
  endif()
  get_target_property(_dirs ${target} INTERFACE_INCLUDE_DIRECTORIES)
  if(NOT _dirs)
    return()
  endif()
  set(_stable_dirs "")
  set(_index 0)
  foreach(_dir IN LISTS _dirs)
    if(NOT _dir MATCHES "pip-build-env-" OR NOT IS_DIRECTORY "${_dir}")
      list(APPEND _stable_dirs "${_dir}")
      continue()
    endif()
    set(_dest "${CMAKE_BINARY_DIR}/_deps/${name}/include${_index}")
    math(EXPR _index "${_index} + 1")
    file(GLOB_RECURSE _files RELATIVE "${_dir}" "${_dir}/*")
    foreach(_file IN LISTS _files)
      get_filename_component(_sub "${_dest}/${_file}" DIRECTORY)
      file(MAKE_DIRECTORY "${_sub}")
      file(COPY_FILE "${_dir}/${_file}" "${_dest}/${_file}" ONLY_IF_DIFFERENT)
    endforeach()
    list(APPEND _stable_dirs "${_dest}")
  endforeach()
  set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_stable_dirs}")
endfunction()
