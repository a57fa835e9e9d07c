# strideplan_embed_table(TARGET TABLE [NAME] [LAYOUT LAYOUT_FILE])
#
# Compiles a table into a firmware image: writes NAME.h into the build tree, holding the bytes
# of TABLE (a .sptable) as `alignas(8) inline constexpr std::uint8_t NAME[]` and
# `NAME_size`, and adds its folder to TARGET's include path, so a source can
#   #include "NAME.h"
#   strideplan::TableView view;
#   strideplan::view_table(NAME, NAME_size, view);   // validated in place (tables/README.md)
# NAME defaults to TABLE's file name without extension and must be a C identifier that is no C or
# C++ keyword and not reserved (no leading or trailing _, no __); the file name is written into
# the header's comment with its unsafe bytes as \xHH (the same checks and escapes as export-c's,
# python/strideplan/cli/export_c.py). Pure CMake
# (file(READ ... HEX)): no Python when the firmware is built. The header is byte for byte the
# one `strideplan export-c TABLE -o NAME.h` writes. It is regenerated when TABLE changes (the
# table is a configure dependency) and rewritten only when its text changes.
#
# LAYOUT LAYOUT_FILE: the header also holds the table's planner layout, the bytes of LAYOUT_FILE,
# as `NAME_layout[]` and `NAME_layout_size`, for
#   strideplan::view_planner_layout(view, NAME_layout, NAME_layout_size);  // in flash, no RAM
# (the header `strideplan export-c TABLE -o NAME.h --layout` writes). The layout is computed by
# the C++ core, which a cross build cannot run at build time, so LAYOUT_FILE is made beforehand
# on a host: `strideplan export-c TABLE --layout-bytes LAYOUT_FILE` (docs/embedded.md). Its size
# is checked here against the table's header (H, P, format version); its bits at run time, by
# view_planner_layout, which refuses a layout that is not, bit for bit, the table's.
include_guard(GLOBAL)

# Sets `out` to why `name` cannot name the array (NAME and NAME_size at global scope), else "".
function(_strideplan_embed_name_error name out)
  # The keywords of C23 and C++23 and C++'s alternative tokens (export-c's C_KEYWORDS).
  # cmake-format: off
  set(_keywords
      alignas alignof and and_eq asm auto bitand bitor bool break case catch char char8_t char16_t
      char32_t class co_await co_return co_yield compl concept const const_cast consteval constexpr
      constinit continue decltype default delete do double dynamic_cast else enum explicit export
      extern false float for friend goto if inline int long mutable namespace new noexcept not
      not_eq nullptr operator or or_eq private protected public register reinterpret_cast requires
      restrict return short signed sizeof static static_assert static_cast struct switch template
      this thread_local throw true try typedef typeid typename typeof typeof_unqual union unsigned
      using virtual void volatile wchar_t while xor xor_eq)
  # cmake-format: on
  set(_why "")
  if(NOT name MATCHES "^[A-Za-z_][A-Za-z0-9_]*$")
    string(CONCAT _why "is not a C identifier; pass NAME (ASCII letters, digits and _, "
                  "not starting with a digit)")
  elseif(name IN_LIST _keywords)
    set(_why "is a C or C++ keyword; pass NAME")
  elseif(name MATCHES "^_|_$|__")
    string(CONCAT _why "is reserved in C and C++ (a leading _, __, or a trailing _ that puts __ "
                  "in ${name}_size); pass NAME")
  endif()
  set(${out} "${_why}" PARENT_SCOPE)
endfunction()

# Sets `out` to the file name `text` as the header's comment shows it: printable ASCII kept
# except \, ? and *, every other byte as \xHH (a newline can neither end the comment nor splice it).
function(_strideplan_embed_comment_text text out)
  set(_shown "")
  string(LENGTH "${text}" _n)
  if(_n GREATER 0)
    math(EXPR _last "${_n} - 1")
    foreach(_i RANGE ${_last})
      string(SUBSTRING "${text}" ${_i} 1 _c)
      if(_c MATCHES "^[ -~]$" AND NOT _c MATCHES "[\\?*]")
        string(APPEND _shown "${_c}")
      else()
        string(HEX "${_c}" _hex)
        string(APPEND _shown "\\x${_hex}")
      endif()
    endforeach()
  endif()
  set(${out} "${_shown}" PARENT_SCOPE)
endfunction()

# Sets `out` to the bytes of `hex` (two hex digits a byte) as the header's array initialiser: 12
# bytes per line, "0x53, 0x50, ...," with the lines joined by a newline and two spaces.
function(_strideplan_embed_bytes hex out)
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1, " _body "${hex}")
  string(REPEAT "0x[0-9a-f][0-9a-f], " 12 _line) # (CMake regexes have no {n})
  string(REGEX REPLACE "(${_line})" "\\1\n" _body "${_body}")
  string(REPLACE ", \n" ",\n  " _body "${_body}")
  string(REGEX REPLACE ", $" "," _body "${_body}")
  string(REGEX REPLACE ",\n  $" "," _body "${_body}")
  set(${out} "${_body}" PARENT_SCOPE)
endfunction()

# Sets `out` to the little-endian u32 at byte `offset` of `hex` (a file read as HEX).
function(_strideplan_embed_u32 hex offset out)
  math(EXPR _at "2 * ${offset}")
  set(_value "")
  foreach(_k 6 4 2 0)
    math(EXPR _i "${_at} + ${_k}")
    string(SUBSTRING "${hex}" ${_i} 2 _byte)
    string(APPEND _value "${_byte}")
  endforeach()
  math(EXPR _value "0x${_value}")
  set(${out} "${_value}" PARENT_SCOPE)
endfunction()

function(strideplan_embed_table target table)
  cmake_parse_arguments(PARSE_ARGV 2 _arg "" "LAYOUT" "")
  if("LAYOUT" IN_LIST _arg_KEYWORDS_MISSING_VALUES)
    message(FATAL_ERROR "strideplan_embed_table: LAYOUT needs the layout file "
                        "(strideplan export-c TABLE --layout-bytes FILE)")
  endif()
  # NAME is the one argument besides LAYOUT FILE (it may be "", to be refused).
  math(EXPR _extra "${ARGC} - 2")
  if(DEFINED _arg_LAYOUT)
    math(EXPR _extra "${_extra} - 2")
  endif()
  if(_extra GREATER 1)
    message(
      FATAL_ERROR "strideplan_embed_table(TARGET TABLE [NAME] [LAYOUT FILE]): too many arguments")
  endif()
  if(NOT TARGET ${target})
    message(FATAL_ERROR "strideplan_embed_table: ${target} is not a target")
  endif()
  get_filename_component(_path "${table}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  get_filename_component(_file "${_path}" NAME)
  if(_extra EQUAL 1)
    set(_name "${_arg_UNPARSED_ARGUMENTS}")
  else()
    get_filename_component(_name "${_path}" NAME_WLE)
  endif()
  _strideplan_embed_name_error("${_name}" _why)
  if(NOT _why STREQUAL "")
    message(FATAL_ERROR "strideplan_embed_table: array name '${_name}' ${_why}")
  endif()
  if(NOT EXISTS "${_path}" OR IS_DIRECTORY "${_path}")
    message(FATAL_ERROR "strideplan_embed_table: table file ${_path} not found")
  endif()
  file(SIZE "${_path}" _size)
  file(READ "${_path}" _hex HEX)
  # The magic "SPTABLE\0" (format check 1); every other check is view_table's, at run time.
  if(_size LESS 136 OR NOT _hex MATCHES "^53505441424c4500")
    message(FATAL_ERROR "strideplan_embed_table: ${_path} is not a strideplan table")
  endif()
  _strideplan_embed_bytes("${_hex}" _body)
  _strideplan_embed_comment_text("${_file}" _shown)
  set(_dir "${CMAKE_CURRENT_BINARY_DIR}/strideplan_embed/${target}")
  string(
    CONCAT _text
           "// ${_name}: the strideplan table ${_shown} (${_size} bytes) as a const byte array.\n"
           "// Generated (strideplan export-c or strideplan_embed_table); do not edit. Use it in\n"
           "// place: strideplan::view_table(${_name}, ${_name}_size, view) (8-byte aligned).\n"
           "#pragma once\n"
           "\n"
           "#include <cstddef>\n"
           "#include <cstdint>\n"
           "\n"
           "alignas(8) inline constexpr std::uint8_t ${_name}[${_size}] = {\n"
           "  ${_body}\n"
           "};\n"
           "inline constexpr std::size_t ${_name}_size = ${_size};\n")
  if(DEFINED _arg_LAYOUT)
    get_filename_component(_lpath "${_arg_LAYOUT}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    if(NOT EXISTS "${_lpath}" OR IS_DIRECTORY "${_lpath}")
      message(FATAL_ERROR "strideplan_embed_table: layout file ${_lpath} not found")
    endif()
    # planner_layout_doubles (table.hpp) of the table's H, P and format version, in bytes.
    _strideplan_embed_u32("${_hex}" 8 _version)
    _strideplan_embed_u32("${_hex}" 24 _h)
    _strideplan_embed_u32("${_hex}" 28 _p)
    if(_version EQUAL 2)
      set(_arrays 18)
    else()
      set(_arrays 16)
    endif()
    math(EXPR _lsize "8 * ${_h} * ${_arrays} * ((${_p} + 3) / 4 * 4 + 4)")
    file(SIZE "${_lpath}" _lgot)
    if(NOT _lgot EQUAL _lsize)
      message(
        FATAL_ERROR
          "strideplan_embed_table: ${_lpath} holds ${_lgot} bytes, not the ${_lsize} of the "
          "planner layout of ${_path}: write it with strideplan export-c TABLE --layout-bytes FILE")
    endif()
    file(READ "${_lpath}" _lhex HEX)
    _strideplan_embed_bytes("${_lhex}" _lbody)
    string(
      CONCAT _text
             "${_text}"
             "\n"
             "// ${_name}_layout: the table's planner layout (${_lsize} bytes), read in place\n"
             "// after view_table: strideplan::view_planner_layout(view, ${_name}_layout,\n"
             "// ${_name}_layout_size) (8-byte aligned; refused unless it is this table's).\n"
             "alignas(8) inline constexpr std::uint8_t ${_name}_layout[${_lsize}] = {\n"
             "  ${_lbody}\n"
             "};\n"
             "inline constexpr std::size_t ${_name}_layout_size = ${_lsize};\n")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_lpath}")
  endif()
  set(_header "${_dir}/${_name}.h")
  set(_old "")
  if(EXISTS "${_header}")
    file(READ "${_header}" _old)
  endif()
  if(NOT _old STREQUAL _text)
    file(WRITE "${_header}" "${_text}")
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_path}")
  target_include_directories(${target} PRIVATE "${_dir}")
  target_sources(${target} PRIVATE "${_header}")
endfunction()
