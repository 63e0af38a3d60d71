; Timed Delivery: the paper's Delivery with several robots whose moves take the time their
; paths take at their top speed; a door slides open as a motion of its own, and loading,
; parking and unloading take a fixed second. A robot does one thing at a time (`idle`: a
; move changes its pose only at its end, so nothing else would keep a robot from driving off
; while it loads). Each robot has its own numeric capacity. A
; robot configuration is `occupied` from the moment a robot sets off for it until that robot
; has left it, so no two robots head for one configuration and no parcel is put down on a
; configuration a robot stands on (parcels have no geometry; the sequential domain keeps
; only its one robot off a configuration it covers).
(define (domain timed-delivery)
  (:requirements :typing :object-fluents :numeric-fluents :negative-preconditions
                 :durative-actions :motion-constraints)
  (:types robot door - movable
          robot-conf door-conf - configuration
          parcel spot)
  (:predicates (at ?p - parcel ?s - spot) (clear ?s - spot) (carrying ?r - robot ?p - parcel)
               (serves ?c - robot-conf ?s - spot)   ; from c the robot reaches spot s
               (covers ?s - spot ?c - robot-conf)   ; a parcel at s stands on c
               (standalone ?s - spot)               ; s covers no configuration
               (fits ?p - parcel ?s - spot)         ; s is a delivery spot of p's colour
               (parking ?s - spot)                  ; s is a pick-up spot
               (blocked ?c - robot-conf) (occupied ?c - robot-conf) (delivered ?p - parcel)
               (idle ?r - robot))                   ; the robot is in no action
  (:functions (pose ?r - robot) - robot-conf
              (door-pose ?d - door) - door-conf
              (open-pose ?d - door) - door-conf
              (carried ?r - robot) - number
              (capacity ?r - robot) - number)

  (:durative-action move
    :parameters (?r - robot ?from ?to - robot-conf)
    :duration (= ?duration (motion-time))
    :condition (and (at start (idle ?r)) (at start (= (pose ?r) ?from))
                    (at start (not (blocked ?to))) (at start (not (occupied ?to)))
                    (over all (path ?r ?from ?to
                                    :avoid (forall (?d - door) (?d (door-pose ?d)))
                                           (forall (?o - robot) (?o (pose ?o))))))
    :effect (and (at start (not (idle ?r))) (at end (idle ?r))
                 (at start (occupied ?to))
                 (at end (not (occupied ?from))) (at end (assign (pose ?r) ?to))))

  (:durative-action open
    :parameters (?d - door ?from ?to - door-conf)
    :duration (= ?duration (motion-time))
    :condition (and (at start (= (door-pose ?d) ?from)) (at start (= (open-pose ?d) ?to))
                    (over all (path ?d ?from ?to
                                    :avoid (forall (?r - robot) (?r (pose ?r)))
                                           (forall (?o - door) (?o (door-pose ?o))))))
    :effect (at end (assign (door-pose ?d) ?to)))

  ; the parcel leaves its spot at the start (no other robot takes it meanwhile), the robot
  ; holds it at the end; the robot stays where it is all along
  (:durative-action load
    :parameters (?r - robot ?p - parcel ?c - robot-conf ?s - spot)
    :duration (= ?duration 1)
    :condition (and (at start (idle ?r)) (at start (= (pose ?r) ?c))
                    (over all (= (pose ?r) ?c))
                    (at start (serves ?c ?s)) (at start (at ?p ?s)) (at start (standalone ?s))
                    (at start (< (carried ?r) (capacity ?r))))
    :effect (and (at start (not (idle ?r))) (at end (idle ?r))
                 (at start (not (at ?p ?s))) (at start (increase (carried ?r) 1))
                 (at start (not (delivered ?p)))
                 (at end (clear ?s)) (at end (carrying ?r ?p))))

  (:durative-action load-covering
    :parameters (?r - robot ?p - parcel ?c - robot-conf ?s - spot ?b - robot-conf)
    :duration (= ?duration 1)
    :condition (and (at start (idle ?r)) (at start (= (pose ?r) ?c))
                    (over all (= (pose ?r) ?c))
                    (at start (serves ?c ?s)) (at start (at ?p ?s)) (at start (covers ?s ?b))
                    (at start (< (carried ?r) (capacity ?r))))
    :effect (and (at start (not (idle ?r))) (at end (idle ?r))
                 (at start (not (at ?p ?s))) (at start (increase (carried ?r) 1))
                 (at start (not (delivered ?p)))
                 (at end (clear ?s)) (at end (carrying ?r ?p)) (at end (not (blocked ?b)))))

  ; the spot is taken at the start, so no other robot puts a parcel there meanwhile
  (:durative-action park
    :parameters (?r - robot ?p - parcel ?c - robot-conf ?s - spot)
    :duration (= ?duration 1)
    :condition (and (at start (idle ?r)) (at start (= (pose ?r) ?c))
                    (over all (= (pose ?r) ?c))
                    (at start (serves ?c ?s)) (at start (clear ?s)) (at start (parking ?s))
                    (at start (carrying ?r ?p)))
    :effect (and (at start (not (idle ?r))) (at end (idle ?r))
                 (at start (not (clear ?s))) (at start (not (carrying ?r ?p)))
                 (at end (at ?p ?s)) (at end (decrease (carried ?r) 1))))

  (:durative-action unload
    :parameters (?r - robot ?p - parcel ?c - robot-conf ?s - spot)
    :duration (= ?duration 1)
    :condition (and (at start (idle ?r)) (at start (= (pose ?r) ?c))
                    (over all (= (pose ?r) ?c))
                    (at start (serves ?c ?s)) (at start (clear ?s)) (at start (fits ?p ?s))
                    (at start (standalone ?s)) (at start (carrying ?r ?p)))
    :effect (and (at start (not (idle ?r))) (at end (idle ?r))
                 (at start (not (clear ?s))) (at start (not (carrying ?r ?p)))
                 (at end (at ?p ?s)) (at end (delivered ?p)) (at end (decrease (carried ?r) 1))))

  ; a parcel put on a front spot stands on the configuration behind: nobody may be there,
  ; and nobody may set off for it while the parcel is put down
  (:durative-action unload-covering
    :parameters (?r - robot ?p - parcel ?c - robot-conf ?s - spot ?b - robot-conf)
    :duration (= ?duration 1)
    :condition (and (at start (idle ?r)) (at start (= (pose ?r) ?c))
                    (over all (= (pose ?r) ?c))
                    (at start (serves ?c ?s)) (at start (clear ?s)) (at start (fits ?p ?s))
                    (at start (covers ?s ?b)) (at start (carrying ?r ?p))
                    (at start (not (occupied ?b))))
    :effect (and (at start (not (idle ?r))) (at end (idle ?r))
                 (at start (not (clear ?s))) (at start (not (carrying ?r ?p)))
                 (at start (blocked ?b))
                 (at end (at ?p ?s)) (at end (delivered ?p))
                 (at end (decrease (carried ?r) 1)))))
