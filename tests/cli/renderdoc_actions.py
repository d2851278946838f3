#!/usr/bin/python3
"""Opens a RenderDoc capture with RenderDoc's Python module (Debian's python3-renderdoc,
for /usr/bin/python3) and prints, as JSON: the debug regions of its actions in order
(every action RenderDoc marks PushMarker, depth first) and the names of its resources.
Used by tests/cli/renderdoc.rs. A step RenderDoc cannot do prints its own message and
exits 3."""
import json
import sys

import renderdoc as rd

rd.InitialiseReplay(rd.GlobalEnvironment(), [])
capture = rd.OpenCaptureFile()
result = capture.OpenFile(sys.argv[1], "", None)
if result != rd.ResultCode.Succeeded:
    print(f"RenderDoc cannot open {sys.argv[1]}: {result}", file=sys.stderr)
    sys.exit(3)
if not capture.LocalReplaySupport():
    print(f"RenderDoc cannot replay {sys.argv[1]} here: {capture.DriverName()}", file=sys.stderr)
    sys.exit(3)
result, controller = capture.OpenCapture(rd.ReplayOptions(), None)
if result != rd.ResultCode.Succeeded:
    print(f"RenderDoc cannot replay {sys.argv[1]}: {result}", file=sys.stderr)
    sys.exit(3)
structured = controller.GetStructuredFile()
regions = []


def walk(actions, depth):
    for action in actions:
        if action.flags & rd.ActionFlags.PushMarker:
            regions.append({"name": action.GetName(structured), "depth": depth,
                            "children": [c.GetName(structured) for c in action.children]})
        walk(action.children, depth + 1)


walk(controller.GetRootActions(), 0)
resources = [r.name for r in controller.GetResources()]
print(json.dumps({"driver": capture.DriverName(), "regions": regions, "resources": resources}))
controller.Shutdown()
capture.Shutdown()
rd.ShutdownReplay()
