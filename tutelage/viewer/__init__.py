"""The browser viewer (viser) of a run, live or replayed, and the recorder that feeds it.

    session --observer--> recorder.RunRecorder --> run_record.RunRecord --> app.Viewer
                                                     (saved as a run file)    (viser)

The viewer draws only what the recorder captured from the robot's mind (the POM, the
controller, attention), never simulator state. Modules: `recorder` (session ->
record), `meshes` (shapes -> triangle meshes), `scene` (the 3-D scene), `panels`
(the GUI panels), `learning` (skill and segmentation views), `player` (playback),
`scenarios` (what `tutelage view SCENARIO` can run), `app` (server and CLI entry).
Only `app`, `scene`, `panels`, `player` and `learning` import viser; this package's
`__init__` imports nothing, so recording stays free of it.
"""
