cmake_minimum_required(VERSION 3.25)
# Fails when a concern library of scenes/ uses code of a concern it does not reach:
#   cmake -DCONCERN=<name> -DOWN=<its archive> -DUNREACHED=<a.a;b.a;...> -DFORBIDDEN=<term;...>
#         -P check_concerns.cmake
# UNREACHED are the static libraries the concern must not use: every concern of scenes/ that it
# does not reach through its USES (scenes/CMakeLists.txt), the renderer and the MPI evaluator.
# Every symbol the concern's archive leaves undefined (nm -u) must not be defined (a strong
# definition, nm --defined-only: T, D, B, R) by one of them, and no undefined symbol may name a
# FORBIDDEN term (nm -C: animat::tools::, a module with no archive to look in). What remains
# resolves to the concern itself, the concerns it reaches, the lower modules (neural, engine,
# ga) and third-party libraries.
foreach(archive IN LISTS OWN UNREACHED)
  if(NOT EXISTS "${archive}")
    message(FATAL_ERROR "concerns: no archive '${archive}'")
  endif()
endforeach()
set(own "${OWN}")

# "member: symbol" for each line of `nm -A -P` whose type matches `types`.
function(symbols archive flags types out)
  execute_process(COMMAND nm -A -P ${flags} "${archive}" OUTPUT_VARIABLE text RESULT_VARIABLE rc ERROR_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "concerns: nm ${flags} ${archive} failed (${rc})")
  endif()
  string(REGEX MATCHALL "[^\n]+" lines "${text}")
  set(names "")
  set(where "")
  foreach(line IN LISTS lines)
    # nm -A -P: "path/lib.a[member.o]: symbol TYPE [value size]"
    if(line MATCHES "\\[([^]]+)\\]: ([^ ]+) (${types})( |$)")
      list(APPEND names "${CMAKE_MATCH_2}")
      list(APPEND where "${CMAKE_MATCH_1}")
    endif()
  endforeach()
  set(${out}_names "${names}" PARENT_SCOPE)
  set(${out}_where "${where}" PARENT_SCOPE)
endfunction()

symbols("${own}" "-u" "U" used)
set(found "")
foreach(archive IN LISTS UNREACHED)
  symbols("${archive}" "--defined-only" "[TDBR]" defined)
  # The used names this archive defines: the used list without them, taken from the used list.
  set(rest ${used_names})
  if(defined_names AND rest)
    list(REMOVE_ITEM rest ${defined_names})
  endif()
  set(hits ${used_names})
  if(rest AND hits)
    list(REMOVE_ITEM hits ${rest})
  endif()
  list(REMOVE_DUPLICATES hits)
  get_filename_component(archive_name "${archive}" NAME)
  foreach(symbol IN LISTS hits)
    list(FIND used_names "${symbol}" i)
    list(GET used_where ${i} member)
    execute_process(COMMAND c++filt "${symbol}" OUTPUT_VARIABLE readable OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND found "${member} uses ${readable} of ${archive_name}")
  endforeach()
endforeach()
if(FORBIDDEN)
  execute_process(COMMAND nm -A -C -u "${own}" OUTPUT_VARIABLE readable_used)
  string(REGEX MATCHALL "[^\n]+" lines "${readable_used}")
  foreach(line IN LISTS lines)
    foreach(term IN LISTS FORBIDDEN)
      string(FIND "${line}" "${term}" pos)
      if(NOT pos EQUAL -1)
        list(APPEND found "'${term}': ${line}")
      endif()
    endforeach()
  endforeach()
endif()
if(found)
  list(LENGTH found count)
  list(JOIN found "\n  " found)
  message(FATAL_ERROR "concerns: ${CONCERN} (${own}) uses ${count} symbols of concerns or modules it does not reach:\n  ${found}")
endif()
message(STATUS "concerns: ${CONCERN} uses only what it reaches")
