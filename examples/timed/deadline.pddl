; The door is open at the start and closes for good 25 s later (a timed initial literal):
; r1 must be through it by then.
(define (problem deadline)
  (:domain timed)
  (:map "deadline.yaml")
  (:objects r1 - robot d0 - door s1 g1 b0 - robot-conf c0 - door-conf)
  (:init
    (= (pose r1) s1)
    (= (door-pose d0) c0)
    (= (button d0) b0)
    (open d0)
    (at 25 (not (open d0))))
  (:goal (= (pose r1) g1)))
