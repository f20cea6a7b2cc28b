"""SOEM (through pysoem) as an independent EtherCAT MainDevice on one network interface.

Not a pytest: runtime/tests/ethercat_pysoem.rs runs it inside the network namespace whose
veth pair carries the emulated ESC line (``ip netns exec NS .venv/bin/python THIS ...``),
then compares what it prints with the emulator's own state. It brings the bus up the way
SOEM's examples do: config_init (scan, SII, mailboxes, PRE-OP), SDO uploads over CoE,
config_map (PDO assignment by CoE, FMMUs, SAFE-OP), then OP with process data exchanged.

Prints one JSON object on stdout; on a failure it names the step and exits 1.
"""

import argparse
import json
import sys

import pysoem

STATES = {
    pysoem.INIT_STATE: "INIT",
    pysoem.PREOP_STATE: "PRE-OP",
    pysoem.SAFEOP_STATE: "SAFE-OP",
    pysoem.OP_STATE: "OP",
}
# state_check's timeout for one transition [us]
TRANSITION_US = 200_000
PYSOEM_ERRORS = (
    pysoem.ConfigMapError,
    pysoem.EepromError,
    pysoem.MailboxError,
    pysoem.PacketError,
    pysoem.SdoError,
    pysoem.WkcError,
)
# process-data exchanges tried before OP must have been reached
OP_ATTEMPTS = 200


class StepFailed(Exception):
    """A bring-up step did not give what it should."""


def state_name(state):
    error = " + ERROR" if state & 0x10 else ""
    return STATES.get(state & 0x0F, hex(state & 0x0F)) + error


def subdevices_report(master):
    """Each SubDevice's identity and AL state as SOEM last read them."""
    master.read_state()
    return [
        {
            "position": position,
            "name": slave.name,
            "vendor_id": slave.man,
            "product_code": slave.id,
            "revision": slave.rev,
            "state": state_name(slave.state),
            "al_status_code": slave.al_status,
        }
        for position, slave in enumerate(master.slaves)
    ]


def sdo_upload(slave, index, subindex, decode):
    """The object's value, or what refused it (a real drive may not have 0x1008)."""
    try:
        return decode(slave.sdo_read(index, subindex))
    except (pysoem.SdoError, pysoem.MailboxError, pysoem.WkcError) as error:
        return {"refused": f"{type(error).__name__}: {error}"}


def exchange(master):
    master.send_processdata()
    return master.receive_processdata(10_000)


def bring_up(master, outputs, cycles, report):
    found = master.config_init()
    if found <= 0:
        raise StepFailed(f"config_init found no SubDevice (returned {found})")
    report["found"] = found
    report["subdevices"] = subdevices_report(master)
    report["sdo"] = [
        {
            "vendor_id": sdo_upload(slave, 0x1018, 1, lambda b: int.from_bytes(b, "little")),
            "device_name": sdo_upload(slave, 0x1008, 0, lambda b: b.decode("ascii", "replace")),
        }
        for slave in master.slaves
    ]
    report["io_map_bytes"] = master.config_map()
    reached = master.state_check(pysoem.SAFEOP_STATE, TRANSITION_US)
    if reached != pysoem.SAFEOP_STATE:
        report["subdevices"] = subdevices_report(master)
        raise StepFailed(f"config_map: SAFE-OP not reached (lowest state {state_name(reached)})")
    if len(outputs) != found:
        raise StepFailed(f"{len(outputs)} output images given for {found} SubDevices")
    for position, (slave, image) in enumerate(zip(master.slaves, outputs)):
        if len(slave.output) != len(image):
            raise StepFailed(
                f"SubDevice {position}: RxPDO is {len(slave.output)} bytes, {len(image)} given"
            )
        slave.output = image
    report["expected_wkc"] = master.expected_wkc
    exchange(master)
    master.state = pysoem.OP_STATE
    master.write_state()
    for _ in range(OP_ATTEMPTS):
        exchange(master)
        if master.state_check(pysoem.OP_STATE, 5_000) == pysoem.OP_STATE:
            break
    else:
        report["subdevices"] = subdevices_report(master)
        raise StepFailed("OP not reached")
    report["wkc"] = [exchange(master) for _ in range(cycles)]
    report["subdevices"] = subdevices_report(master)
    report["inputs"] = [slave.input.hex() for slave in master.slaves]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--interface", required=True)
    parser.add_argument(
        "--outputs", required=True, help="each SubDevice's RxPDO image in hex, comma-separated"
    )
    parser.add_argument("--cycles", type=int, default=10)
    args = parser.parse_args()
    outputs = [bytes.fromhex(image) for image in args.outputs.split(",")]
    report = {"pysoem": pysoem.__version__, "interface": args.interface}
    master = pysoem.Master()
    try:
        master.open(args.interface)
        bring_up(master, outputs, args.cycles, report)
    except (StepFailed, ConnectionError, *PYSOEM_ERRORS) as error:
        report["error"] = f"{type(error).__name__}: {error}"
        print(json.dumps(report))
        sys.exit(1)
    finally:
        master.close()
    print(json.dumps(report))


if __name__ == "__main__":
    main()
