# idprtl_module_skipped(NAME OUT): OUT is ON when the file stem NAME belongs to a module listed
# in IDPRTL_SKIP_MODULES (NAME is "<module>" or begins with "<module>_").
function(idprtl_module_skipped name out)
  set(skipped OFF)
  foreach(skip IN LISTS IDPRTL_SKIP_MODULES)
    if(name MATCHES "^${skip}(_|$)")
      set(skipped ON)
    endif()
  endforeach()
  set(${out} ${skipped} PARENT_SCOPE)
endfunction()
