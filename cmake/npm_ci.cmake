# Installs the npm packages of a package-lock.json into DIR (`npm ci`), for the browser monitor and
# its tests. Run as `cmake -DNPM=<npm> -DDIR=<dir> [-DARGS=--omit=dev] -P npm_ci.cmake` at build
# time, with package.json and package-lock.json already in DIR.
#
# What is installed is pinned by the lock file: every package's sha512 `integrity`, which npm
# checks on each tarball. Where the registry's TLS certificate is not trusted here (a machine
# whose egress goes through an intercepting proxy whose certificate authority is not installed,
# as in a bare Debian chroot), it says so and installs again without the certificate check, the
# lock file's hashes still checked.
separate_arguments(extra UNIX_COMMAND "${ARGS}")
set(npm_ci ${NPM} ci --prefix ${DIR} --ignore-scripts --no-audit --no-fund --loglevel=error ${extra})
set(system_cas /etc/ssl/certs/ca-certificates.crt)
set(cafile "")
if(EXISTS ${system_cas})
  set(cafile --cafile=${system_cas})  # the system's certificate authorities, not only Node's
endif()
execute_process(COMMAND ${npm_ci} ${cafile} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
set(untrusted "SELF_SIGNED_CERT|UNABLE_TO_GET_ISSUER_CERT|UNABLE_TO_VERIFY_LEAF_SIGNATURE|CERT_UNTRUSTED")
if(NOT rc EQUAL 0 AND "${out}${err}" MATCHES "${untrusted}")
  message(WARNING "npm: the registry's certificate is not trusted on this machine "
                  "(${CMAKE_MATCH_0}); installing again with package-lock.json's sha512 hashes "
                  "as the only check of the packages")
  execute_process(COMMAND ${npm_ci} --strict-ssl=false RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
endif()
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "npm ci in ${DIR} failed (${rc}):\n${out}${err}")
endif()
