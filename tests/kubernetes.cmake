# The Kubernetes manifests of scripts/kubernetes/ checked outside Kubernetes
# (no cluster here; docs/cluster.md): they agree with each other and with
# scripts/container/Containerfile, and their shard and merge commands, run by
# bash for every completion index, give the one-process dataset byte for
# byte (tests/kubernetes/manifests.py).  Debian's /usr/bin/python3 with
# python3-yaml (scripts/install-deps.sh).
find_program(SP_K8S_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME kubernetes_manifests
         COMMAND ${SP_K8S_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/kubernetes/manifests.py
                 $<TARGET_FILE:synthpipe_cli> ${CMAKE_CURRENT_BINARY_DIR}/kubernetes/work)
set_tests_properties(kubernetes_manifests PROPERTIES TIMEOUT 300)
