; Fetch b1 from the left room to d in the right room, through the doorway, where a chair
; stands: the robot must carry the chair out of the way first.
(define (problem fetch-b1-chair)
  (:domain fetch)
  (:map "fetch-chair.yaml")
  (:objects r1 - robot b1 - box h1 - chair s kp kd kc kcd - robot-conf p1 d c0 c1 - box-conf)
  (:init
    (= (pose r1) s)
    (hand-empty r1)
    (= (box-pose b1) p1)
    (= (box-pose h1) c0)
    (reaches kp p1)
    (reaches kd d)
    (reaches kc c0)
    (reaches kcd c1))
  (:goal (= (box-pose b1) d)))
