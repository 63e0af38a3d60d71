; Delivery (after IPC's delivery, the paper's section 5): a robot with a load capacity takes
; red and green parcels to two rows of delivery spots, red in the front row and green in the
; back. Parcels have no geometry; but a parcel on a front spot stands where the robot must
; be to reach the back spot behind it (that robot configuration is `blocked`), so the back
; row must be filled first and a parcel already in the way must be moved. Doors block
; passages and slide open with a motion of their own, as in Maze; `move` avoids them.
(define (domain delivery)
  (:requirements :typing :object-fluents :numeric-fluents :negative-preconditions
                 :motion-constraints)
  (:types robot door - movable
          robot-conf door-conf - configuration
          parcel spot)
  (:predicates (at ?p - parcel ?s - spot) (clear ?s - spot) (carrying ?r - robot ?p - parcel)
               (serves ?c - robot-conf ?s - spot)   ; from c the robot reaches spot s
               (covers ?s - spot ?c - robot-conf)   ; a parcel at s stands on c
               (standalone ?s - spot)               ; s covers no configuration
               (fits ?p - parcel ?s - spot)         ; s is a delivery spot of p's colour
               (parking ?s - spot)                  ; s is a pick-up spot
               (blocked ?c - robot-conf) (delivered ?p - parcel))
  (:functions (pose ?r - robot) - robot-conf
              (door-pose ?d - door) - door-conf
              (open-pose ?d - door) - door-conf
              (carried ?r - robot) - number
              (capacity ?r - robot) - number)

  (:action move
    :parameters (?r - robot ?from ?to - robot-conf)
    :precondition (and (= (pose ?r) ?from) (not (blocked ?to))
                       (path ?r ?from ?to :avoid (forall (?d - door) (?d (door-pose ?d)))))
    :effect (assign (pose ?r) ?to))

  (:action open
    :parameters (?d - door ?from ?to - door-conf)
    :precondition (and (= (door-pose ?d) ?from)
                       (= (open-pose ?d) ?to)
                       (path ?d ?from ?to :avoid (forall (?r - robot) (?r (pose ?r)))
                                                 (forall (?o - door) (?o (door-pose ?o)))))
    :effect (assign (door-pose ?d) ?to))

  (:action load
    :parameters (?r - robot ?p - parcel ?c - robot-conf ?s - spot)
    :precondition (and (= (pose ?r) ?c) (serves ?c ?s) (at ?p ?s) (standalone ?s)
                       (< (carried ?r) (capacity ?r)))
    :effect (and (not (at ?p ?s)) (clear ?s) (carrying ?r ?p) (not (delivered ?p))
                 (increase (carried ?r) 1)))

  (:action load-covering
    :parameters (?r - robot ?p - parcel ?c - robot-conf ?s - spot ?b - robot-conf)
    :precondition (and (= (pose ?r) ?c) (serves ?c ?s) (at ?p ?s) (covers ?s ?b)
                       (< (carried ?r) (capacity ?r)))
    :effect (and (not (at ?p ?s)) (clear ?s) (carrying ?r ?p) (not (delivered ?p))
                 (not (blocked ?b)) (increase (carried ?r) 1)))

  (:action park
    :parameters (?r - robot ?p - parcel ?c - robot-conf ?s - spot)
    :precondition (and (= (pose ?r) ?c) (serves ?c ?s) (clear ?s) (parking ?s)
                       (carrying ?r ?p))
    :effect (and (at ?p ?s) (not (clear ?s)) (not (carrying ?r ?p)) (decrease (carried ?r) 1)))

  (:action unload
    :parameters (?r - robot ?p - parcel ?c - robot-conf ?s - spot)
    :precondition (and (= (pose ?r) ?c) (serves ?c ?s) (clear ?s) (fits ?p ?s)
                       (standalone ?s) (carrying ?r ?p))
    :effect (and (at ?p ?s) (not (clear ?s)) (not (carrying ?r ?p)) (delivered ?p)
                 (decrease (carried ?r) 1)))

  (:action unload-covering
    :parameters (?r - robot ?p - parcel ?c - robot-conf ?s - spot ?b - robot-conf)
    :precondition (and (= (pose ?r) ?c) (serves ?c ?s) (clear ?s) (fits ?p ?s)
                       (covers ?s ?b) (carrying ?r ?p) (not (= (pose ?r) ?b)))
    :effect (and (at ?p ?s) (not (clear ?s)) (not (carrying ?r ?p)) (delivered ?p)
                 (blocked ?b) (decrease (carried ?r) 1))))
