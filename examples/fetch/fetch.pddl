; Fetch b1 from the left room to d in the right room, through the doorway.
(define (problem fetch-b1)
  (:domain fetch)
  (:map "fetch.yaml")
  (:objects r1 - robot b1 - box s kp kd - robot-conf p1 d - box-conf)
  (:init
    (= (pose r1) s)
    (hand-empty r1)
    (= (box-pose b1) p1)
    (reaches kp p1)
    (reaches kd d))
  (:goal (= (box-pose b1) d)))
