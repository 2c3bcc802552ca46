# trigrasp-plan given bad input, as a careless or hostile user gives it: each case must end in the
# documented exit status (1 an input or output error, 2 a usage error; never a signal) with a
# message that names the cause. Outputs that cannot be written must fail, not print "Wrote".
# Variables: PLANNER (the executable), WORK (a scratch folder), SANITIZE (non-empty in a
# sanitizer build, where address-space limits cannot be used).
set(scratch ${WORK}/bad_input)
file(REMOVE_RECURSE ${scratch})
file(MAKE_DIRECTORY ${scratch})
set(failures "")

# Runs the planner (or, with SHELL, a /bin/sh line: join its commands with && since a ';' would
# split the argument list) and checks its exit status and that the
# standard output and error together match `pattern`.
function(expect name status pattern)
  cmake_parse_arguments(arg "" "SHELL" "ARGS" ${ARGN})
  if(arg_SHELL)
    execute_process(COMMAND /bin/sh -c "${arg_SHELL}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
      TIMEOUT 120)
  else()
    execute_process(COMMAND ${PLANNER} ${arg_ARGS} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
      TIMEOUT 120)
  endif()
  set(text "${out}${err}")
  if(NOT rc STREQUAL "${status}")
    set(failures "${failures}\n${name}: exit status '${rc}', expected ${status}:\n${text}" PARENT_SCOPE)
  elseif(NOT text MATCHES "${pattern}")
    set(failures "${failures}\n${name}: output does not match '${pattern}':\n${text}" PARENT_SCOPE)
  else()
    message(STATUS "ok: ${name} (exit ${rc})")
  endif()
endfunction()

# 1. A PCD header whose sizes wrap round 64 bits (the report's 146 kB file): refused, no crash.
set(fields "x y z")
set(sizes "")
set(types "")
set(counts "")
foreach(i RANGE 3 8191)
  string(APPEND fields " f${i}")
endforeach()
foreach(i RANGE 1 8192)
  string(APPEND sizes " 8")
  string(APPEND types " F")
  string(APPEND counts " 1048576")
endforeach()
file(WRITE ${scratch}/wrap.pcd "VERSION 0.7\nFIELDS ${fields}\nSIZE${sizes}\nTYPE${types}\nCOUNT${counts}\n"
  "WIDTH 268435456\nHEIGHT 1\nPOINTS 268435456\nDATA binary\n")
expect("crafted PCD header (sizes wrap round)" 1 "wrap\\.pcd.*overflows" ARGS ${scratch}/wrap.pcd)
file(WRITE ${scratch}/square.pcd "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
  "WIDTH 4294967296\nHEIGHT 4294967296\nDATA ascii\n1 2 3\n")
expect("WIDTH x HEIGHT = 2^64" 1 "WIDTH x HEIGHT" ARGS ${scratch}/square.pcd)

# 2. Text under DATA binary: the size does not match, and the message says what it looks like.
file(WRITE ${scratch}/text_as_binary.pcd "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
  "WIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA binary\n0.10 0.2 0.3\n0.2 0.3 0.4\n0.3 0.4 0.5\n")
# The same text when its length happens to be the binary payload's (3 points x 12 bytes).
file(WRITE ${scratch}/text_as_binary_exact.pcd "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
  "WIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA binary\n0.1 0.2 0.3\n0.2 0.3 0.4\n0.3 0.4 0.5\n")
expect("text under DATA binary" 1 "DATA ascii" ARGS ${scratch}/text_as_binary.pcd)
expect("text under DATA binary, of the payload's length" 1 "DATA ascii" ARGS ${scratch}/text_as_binary_exact.pcd)

# 3. Outputs that cannot be written: exit 1 naming the path, never "Wrote".
expect("--json into a missing folder" 1 "/nonexistent/a\\.json" ARGS --json /nonexistent/a.json)
expect("--json onto a directory" 1 "cannot write ${scratch}.*directory" ARGS --json ${scratch})
expect("--json onto /dev/full" 1 "cannot write /dev/full" ARGS --json /dev/full)
file(MAKE_DIRECTORY ${scratch}/locked)
file(WRITE ${scratch}/probe "")
execute_process(COMMAND id -u OUTPUT_VARIABLE uid OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT uid STREQUAL "0")  # root writes into any folder
  file(CHMOD ${scratch}/locked PERMISSIONS OWNER_READ OWNER_EXECUTE)
  expect("--svg into an unwritable folder" 1 "cannot write ${scratch}/locked/p\\.svg" ARGS --svg ${scratch}/locked/p.svg)
  file(CHMOD ${scratch}/locked PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE)
endif()
# A full disk, as a file-size limit: write() fails with EFBIG as it does with ENOSPC (the planner
# ignores SIGXFSZ, which would end it). The SVG (about 400 kB) must not be left cut at the limit.
expect("--svg onto a full disk" 1 "cannot write ${scratch}/full\\.svg"
  SHELL "ulimit -f 64 && exec '${PLANNER}' --svg '${scratch}/full.svg'")
if(EXISTS ${scratch}/full.svg)
  set(failures "${failures}\n--svg onto a full disk left a partial ${scratch}/full.svg")
endif()
file(GLOB leftovers ${scratch}/.trigrasp-*)
if(leftovers)
  set(failures "${failures}\ntemporary files left behind: ${leftovers}")
endif()

# 4. --json - writes only JSON to standard output. A sanitized build runs several times slower: it
# gets a longer budget, so that the plan finds its grasp before the deadline (as in
# check_plan_output.cmake).
set(budget)
if(SANITIZE)
  set(budget --budget 30)
endif()
execute_process(COMMAND ${PLANNER} --json - ${budget} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
string(JSON schema ERROR_VARIABLE json_error GET "${out}" schema)
if(NOT rc EQUAL 0 OR json_error OR NOT schema STREQUAL "trigrasp-plan/4")
  set(failures "${failures}\n--json -: exit ${rc}, standard output is not the JSON (${json_error}):\n${out}")
elseif(NOT err MATCHES "grasp")
  set(failures "${failures}\n--json -: the text report should go to standard error:\n${err}")
else()
  message(STATUS "ok: --json - (standard output parses as JSON)")
endif()

# ... and a closed pipe: an error (exit 1), not death by SIGPIPE (141). `true` reads nothing and
# exits before the plan is written.
execute_process(COMMAND /bin/sh -c "{ '${PLANNER}' --json - 2>'${scratch}/pipe.err'; echo $? >'${scratch}/pipe.status'; } | true"
  TIMEOUT 120)
file(READ ${scratch}/pipe.status pipe_status)
file(READ ${scratch}/pipe.err pipe_err)
string(STRIP "${pipe_status}" pipe_status)
if(NOT pipe_status STREQUAL "1" OR NOT pipe_err MATCHES "standard output")
  set(failures "${failures}\n--json - into a closed pipe: exit '${pipe_status}', expected 1:\n${pipe_err}")
else()
  message(STATUS "ok: --json - into a closed pipe (exit 1)")
endif()

# 5. Threads that cannot start (200 threads' stacks do not fit in 800 MB of address space):
# fewer threads, not an abort. AddressSanitizer reserves terabytes of address space, so skip it there.
if(NOT SANITIZE)
  expect("--threads 200 under ulimit -v 800000" 0 "grasp"
    SHELL "ulimit -v 800000 && exec '${PLANNER}' --threads 200")
endif()

# 7. Numbers parsed strictly, with the option's name.
expect("--seed -1" 2 "--seed" ARGS --seed -1)
expect("--seed nan" 2 "--seed" ARGS --seed nan)
expect("--seed 2.5" 2 "--seed" ARGS --seed 2.5)
expect("--seed 1e30" 2 "--seed" ARGS --seed 1e30)
expect("--triplets -1" 2 "--triplets" ARGS --triplets -1)
expect("--triplets inf" 2 "--triplets" ARGS --triplets inf)
expect("--threads -1" 2 "--threads" ARGS --threads -1)
expect("--budget nan" 2 "--budget" ARGS --budget nan)
expect("--mu inf" 2 "--mu" ARGS --mu inf)
expect("zero quaternion" 2 "quaternion" ARGS --cloud-to-root 0 0 0 0 0 0 0)
expect("inverted crop box" 2 "inverted along x" ARGS --crop 1 0 -1 1 -1 1)
expect("unknown option" 2 "--frobnicate" ARGS --frobnicate)
expect("--budget +-1" 2 "--budget" ARGS --budget +-1)
# A leaf the planner refuses for this cloud's extent (its voxel grid would overflow): a usage error.
expect("--leaf 1e-9" 2 "leaf|voxel" ARGS --leaf 1e-9)

# 10. A directory or a device as input, and a type told by content, not by the extension's case.
expect("a directory as input" 1 "${scratch}.*directory" ARGS ${scratch})
expect("/dev/zero as input" 1 "/dev/zero.*regular file" ARGS /dev/zero)
expect("a missing input" 1 "${scratch}/missing\\.pcd" ARGS ${scratch}/missing.pcd)
file(WRITE ${scratch}/UPPER.PLY "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
  "property float z\nend_header\n0.30 0 0\n0.31 0 0\n0.30 0.01 0\n")
expect("an upper-case .PLY read as PLY" 3 "UPPER\\.PLY: 3 points" ARGS ${scratch}/UPPER.PLY)

if(failures)
  message(FATAL_ERROR "trigrasp-plan on bad input:${failures}")
endif()
