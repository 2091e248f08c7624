"""A packet capture of every interface of the network namespace it runs in (raw AF_PACKET
sockets, as tcpdump takes them): `python _capture.py OUT` writes each frame's bytes to OUT
until SIGINT or SIGTERM, and prints `capturing` once the socket is open. Needs root."""

import signal
import socket
import sys

ETH_P_ALL = 0x0003


def main():
    stop = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(ETH_P_ALL))
    s.settimeout(0.1)
    with open(sys.argv[1], "wb") as out:
        print("capturing", flush=True)
        while not stop:
            try:
                out.write(s.recv(65536))
            except (socket.timeout, InterruptedError):
                continue
    print("capture stopped", flush=True)


if __name__ == "__main__":
    main()
