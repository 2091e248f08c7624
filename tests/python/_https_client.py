"""Requests to a teach page, made from wherever this script runs (a lab PC's network
namespace): `python _https_client.py REQUESTS.json` reads a list of requests and prints one
JSON line per answer, `{"status": …, "body": …}` (`status` 0 and `error` when the connection
failed).

A request: `{"method", "host", "port", "path", "headers", "body", "https": bool, "ca": file,
"cert": [certificate file, key file]}`. Over HTTPS the page's certificate is checked against
`ca` (the classroom's), by the address asked for, as a browser that trusts the classroom's
CA checks it.
"""

import http.client
import json
import ssl
import sys


def ask(r):
    if r.get("https"):
        # No `ca`: the system's trust store, which knows no classroom.
        ctx = ssl.create_default_context(cafile=r.get("ca"))
        if r.get("cert"):
            ctx.load_cert_chain(*r["cert"])
        c = http.client.HTTPSConnection(r["host"], r["port"], context=ctx, timeout=30)
    else:
        c = http.client.HTTPConnection(r["host"], r["port"], timeout=30)
    try:
        body = r.get("body")
        c.request(r.get("method", "GET"), r["path"], body=body.encode() if isinstance(body, str) else body, headers=r.get("headers", {}))
        a = c.getresponse()
        # A stream (the recording) is read for its first bytes only.
        data = a.read1(65536) if r.get("stream") else a.read()
        return {"status": a.status, "type": a.getheader("Content-Type"), "body": data.decode(errors="replace")[:2000], "length": len(data)}
    except (OSError, ssl.SSLError, http.client.HTTPException) as e:
        return {"status": 0, "error": f"{type(e).__name__}: {e}"}
    finally:
        c.close()


if __name__ == "__main__":
    for r in json.load(open(sys.argv[1])):
        print(json.dumps(ask(r)), flush=True)
