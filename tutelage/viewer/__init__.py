"""The browser viewer (viser) of a run, live or replayed, and the recorder that feeds it.

    session --observer--> recorder.RunRecorder --> run_record.RunRecord --> app.Viewer
                                                     (saved as a run file)    (viser)

The viewer draws only what the recorder captured from the robot's mind (the POM, the
controller, attention, the tutor model, the interactive session's chart and learning),
never simulator state. Modules: `recorder` (session -> record), `learning_record` (what
an interactive session adds: chart, learning, learned movements), `meshes` (shapes ->
triangle meshes), `scene` (the 3-D scene), `tutor_painter` (the tutor model's body),
`panels` (the GUI panels), `chart_diagram` (the state chart as SVG) and `chart_panel`,
`learning` (skill, movement and learning views), `player` (playback), `scenarios` (what
`tutelage view SCENARIO` can run), `app` (server and CLI entry). Only `app`, `scene`,
`tutor_painter`, `panels`, `chart_panel`, `player` and `learning` import viser; this
package's `__init__` imports nothing, so recording stays free of it.
"""
