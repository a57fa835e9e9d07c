# Warnings and sanitizers for strideplan's own targets only (never leaked to a parent project).
function(strideplan_target_warnings tgt)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${tgt} PRIVATE -Wall -Wextra -Wpedantic -Wconversion -Wshadow)
    if(STRIDEPLAN_WERROR)
      target_compile_options(${tgt} PRIVATE -Werror)
    endif()
    if(STRIDEPLAN_SANITIZE)
      target_compile_options(${tgt} PRIVATE -fsanitize=${STRIDEPLAN_SANITIZE}
                                            -fno-omit-frame-pointer -fno-sanitize-recover=all)
      target_link_options(${tgt} PRIVATE -fsanitize=${STRIDEPLAN_SANITIZE})
    endif()
  endif()
endfunction()
