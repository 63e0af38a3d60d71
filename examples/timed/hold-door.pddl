; r2 must drive through the doorway, and the door is open only while r1 stands on its
; button: r2's move has to happen while r1 holds the door (required concurrency).
(define (problem hold-door)
  (:domain timed)
  (:map "hold-door.yaml")
  (:objects r1 r2 - robot d0 - door s1 b0 s2 g2 - robot-conf c0 - door-conf)
  (:init
    (= (pose r1) s1)
    (= (pose r2) s2)
    (= (door-pose d0) c0)
    (= (button d0) b0))
  (:goal (= (pose r2) g2)))
