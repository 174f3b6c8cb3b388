#!/usr/bin/env python3
"""A probelessd client using only the Python standard library.

Connects over the unix socket (default) or TCP, watches, and prints the sun
direction and the spherical harmonics of every report.

    probeless_client.py [--socket PATH | --tcp HOST:PORT] [--frame enu|yup|camera] [--count N]
"""
import argparse
import json
import socket
import sys


def connect(args):
    if args.tcp:
        host, _, port = args.tcp.rpartition(":")
        return socket.create_connection((host.strip("[]"), int(port)), timeout=30)
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.settimeout(30)
    s.connect(args.socket)
    return s


def lines(sock):
    """Yields the server's newline-delimited JSON objects."""
    buf = b""
    while True:
        chunk = sock.recv(65536)
        if not chunk:
            return
        buf += chunk
        while b"\n" in buf:
            line, buf = buf.split(b"\n", 1)
            if line.strip():
                yield json.loads(line)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--socket", default="/run/probeless/probeless.sock")
    p.add_argument("--tcp", help="HOST:PORT instead of the unix socket")
    p.add_argument("--frame", default="yup", choices=["enu", "yup", "camera"])
    p.add_argument("--count", type=int, default=0, help="stop after N reports (0: until the daemon ends)")
    args = p.parse_args()

    sock = connect(args)
    request = {"cmd": "watch", "enable": True, "frame": args.frame}
    sock.sendall((json.dumps(request) + "\n").encode())
    seen = 0
    for msg in lines(sock):
        cls = msg.get("class")
        if cls == "VERSION":
            if msg.get("proto_major") != 1:
                sys.exit("unsupported protocol %s" % msg.get("proto"))
            print("probelessd %s, protocol %s" % (msg["release"], msg["proto"]))
        elif cls == "ERROR":
            sys.exit("server error: " + msg["message"])
        elif cls == "ILLUM":
            d = msg["primaryLightDirection"]
            sh = msg["sphericalHarmonicsCoefficients"]
            fmt = lambda v: "null" if v is None else "%.4f" % v
            print("frame %s %s %s sun [%s] E_sun %s conf %s" % (
                msg["frame_index"], msg["time"], msg["model"], ", ".join(fmt(v) for v in d),
                [fmt(v) for v in msg["primaryLightIntensity"]], fmt(msg["confidence"])))
            # 9 RGB coefficients, interleaved: sh[3*k + channel].
            print("  SH (%s, %s): %s" % (msg["sh"]["frame"], msg["sh"]["layout"],
                                         " ".join(fmt(v) for v in sh)))
            seen += 1
            if args.count and seen >= args.count:
                break


if __name__ == "__main__":
    main()
