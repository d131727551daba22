"""Teaching in person: hsl.teach.run.teach serves a live page on loopback from which a person
fills the holes while seeing the robot (hsl.teach.web, .server, .page); `hsl run --teacher web`
calls it.  Robots offer cameras, marks and jogging through hsl.teach.offer.Teleop.

Phases: the interpreter (hsl.interp) runs the episode on the main thread; the web teacher
publishes each question to a Session and waits for the driving tab's answer.
"""
