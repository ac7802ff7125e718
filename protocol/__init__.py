"""The wire contract and nothing else: message schemas (`schema`), the binary codec and its validation (`codec`),
key expressions and the wiring table (`keys`), and the transports (`transport`: Zenoh, in-process). Imports no other
selfnav package, no torch and no simulator."""
