#!/usr/bin/env bash
# tools/vcan-vm from a folder under /tmp (where a user's clone may live): the folder, a --writable folder
# inside it and a file named on the command line are all reachable inside the VM, at the same paths, and
# what the command writes into the --writable folder reaches the host. The VM's own /tmp hides the host's,
# so before these were shown through, the VM stopped with "cannot mount writable ...".
#   vcan_vm_from_tmp_test.sh path/to/tools/vcan-vm
set -euo pipefail
vcan_vm=$1
folder=$(mktemp -d /tmp/hilemu-vcan-vm-test.XXXXXX)
elsewhere=$(mktemp -d /tmp/hilemu-vcan-vm-test.XXXXXX)
trap 'rm -rf "$folder" "$elsewhere"' EXIT
mkdir "$folder/out"
echo "read from the host" >"$folder/input.txt"
echo "named on the command line" >"$elsewhere/argument.txt"
cd "$folder"
output=$("$vcan_vm" --timeout 120 --writable out -- \
  sh -c 'cat input.txt "$1" && ip -o link show vcan0 >/dev/null && echo "written in the VM" >out/result.txt' \
  sh "$elsewhere/argument.txt")
expected=$'read from the host\nnamed on the command line'
if [ "$output" != "$expected" ]; then
  echo "unexpected output from the VM: '$output' (expected '$expected')" >&2
  exit 1
fi
if [ "$(cat out/result.txt 2>/dev/null)" != "written in the VM" ]; then
  echo "the file written into the --writable folder did not reach the host" >&2
  exit 1
fi
echo "tools/vcan-vm works from $folder"
